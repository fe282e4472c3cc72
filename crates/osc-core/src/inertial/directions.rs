//! A fixed latitude/longitude grid of unit vectors: the directions of the sphere maps and the
//! vertices of the ellipsoid surfaces.

use std::f64::consts::PI;

use nalgebra::Vector3;

use crate::{OscError, Result};

/// `rows` × `cols` unit vectors u_ij = (sin θ_i cos φ_j, sin θ_i sin φ_j, cos θ_i), θ_i = π i /
/// (rows − 1) from the +z pole to the −z pole and φ_j = 2π j / (cols − 1): the first and last
/// rows are the poles, the last column repeats the first, so that the grid is a closed surface
/// for plotting (matplotlib's `plot_surface`). Stored row by row (index i·cols + j).
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionGrid {
    rows: usize,
    cols: usize,
    directions: Vec<Vector3<f64>>,
}

impl DirectionGrid {
    /// The grid of `rows` ≥ 2 latitudes and `cols` ≥ 3 longitudes (an
    /// [`OscError::InvalidArgument`] otherwise). Allocates once.
    pub fn new(rows: usize, cols: usize) -> Result<Self> {
        if rows < 2 {
            return Err(OscError::InvalidArgument {
                argument: "rows",
                reason: format!("a direction grid needs at least 2 rows (the poles), got {rows}"),
            });
        }
        if cols < 3 {
            return Err(OscError::InvalidArgument {
                argument: "cols",
                reason: format!("a direction grid needs at least 3 columns, got {cols}"),
            });
        }
        if rows.checked_mul(cols).is_none_or(|c| c > 1 << 24) {
            return Err(OscError::InvalidArgument {
                argument: "rows × cols",
                reason: format!("at most 2^24 directions, got {rows} × {cols}"),
            });
        }
        let mut directions = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            let theta = PI * i as f64 / (rows - 1) as f64;
            let (s, c) = theta.sin_cos();
            for j in 0..cols {
                let phi = 2.0 * PI * j as f64 / (cols - 1) as f64;
                let (sp, cp) = phi.sin_cos();
                directions.push(Vector3::new(s * cp, s * sp, c));
            }
        }
        Ok(Self {
            rows,
            cols,
            directions,
        })
    }

    /// Number of latitudes.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of longitudes.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// rows × cols.
    pub fn len(&self) -> usize {
        self.directions.len()
    }

    /// Never true (a grid has at least 6 directions).
    pub fn is_empty(&self) -> bool {
        self.directions.is_empty()
    }

    /// The unit vectors, row by row.
    pub fn directions(&self) -> &[Vector3<f64>] {
        &self.directions
    }
}
