//! The environment and the sensors of `osc.Simulator`: the compliant plane contact
//! (`set_plane_contact`, `remove_contact`, `contact`), the wrist force/torque sensor
//! (`set_force_torque_sensor`, `remove_force_torque_sensor`), the joint encoders
//! (`set_encoders`) and one sensor sample (`measure`).
//!
//! A second `#[pymethods]` block of [`PySimulator`] (pyo3 feature `multiple-pymethods`): each
//! method is a thin wrapper of the `osc_sim::Simulator` API ([`osc_sim::contact`],
//! [`osc_sim::sensors`]). Every argument is validated here (types, shapes) or by osc-sim
//! (ranges, NaN/inf) and every error is an `osc.OscError` with the Rust error's message; no
//! path panics. Scalar parameters are parsed here rather than by pyo3 so that a wrong type is
//! an `osc.OscError` too (not a `TypeError`).

use osc_sim::contact::{ContactParameters, Plane, PlaneContact};
use osc_sim::sensors::EncoderModel;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::resolve_frame;
use crate::args::{force_torque_sensor_arg, real, seed_arg};
use crate::arrays;
use crate::errors::{osc_error, sim_error};
use crate::reports::{contact_dict, readings_dict};
use crate::simulator::PySimulator;

#[pymethods]
impl PySimulator {
    /// Puts the origin of frame `frame` (the tool point) in compliant contact with the plane
    /// through `point` with unit normal `normal` (base frame; normalised; pointing out of the
    /// surface, into free space), replacing any previous contact. With δ = (p0 − p)·n the
    /// penetration and v_n the normal velocity of the tool point, the plane pushes on the tool
    /// with f_n = max(0, k δ − d v_n) along n when δ > 0, plus regularised Coulomb friction
    /// −μ f_n tanh(|v_t|/v_s) v_t/|v_t|; the arm feels the joint torques J_vᵀ F_plane.
    ///
    /// Args:
    ///     frame: the tool frame, name (or index).
    ///     point: a point p0 (3) of the plane (default the origin).
    ///     normal: the plane normal n (3, non-zero; default +z).
    ///     stiffness: normal stiffness k (N/m, > 0; default 1e4).
    ///     damping: normal damping d (N·s/m, ≥ 0; default 100).
    ///     friction: Coulomb friction coefficient μ (≥ 0; default 0.5).
    ///     slip_velocity: velocity scale v_s of the friction regularisation (m/s, > 0; default
    ///         0.01).
    ///     tool_radius: not used here (the compliant contact is at the tool point); it is the
    ///         radius of the tool ball of `RapierSimulator.set_plane_contact`, the same call.
    ///
    /// Raises:
    ///     OscError: unknown frame, wrong shape or type, NaN/inf, a zero normal or a parameter
    ///         out of range (the simulator is then unchanged).
    #[pyo3(
        signature = (frame, point = None, normal = None, *, stiffness = None, damping = None, friction = None, slip_velocity = None, tool_radius = None),
        text_signature = "(self, frame, point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), *, stiffness=None, damping=None, friction=None, slip_velocity=None, tool_radius=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn set_plane_contact(
        &mut self,
        frame: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
        normal: Option<&Bound<'_, PyAny>>,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        friction: Option<&Bound<'_, PyAny>>,
        slip_velocity: Option<&Bound<'_, PyAny>>,
        tool_radius: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        if tool_radius.is_some_and(|r| !r.is_none()) {
            return Err(osc_error(
                "`tool_radius` is the tool ball of RapierSimulator; the compliant contact of \
                 osc.Simulator is at the tool point",
            ));
        }
        let model = self.sim.model();
        let id = resolve_frame(model, frame)?;
        let name = model
            .frame(id)
            .map_err(crate::errors::core_error)?
            .name
            .clone();
        let p0 = match point.filter(|p| !p.is_none()) {
            Some(p) => arrays::vector3(p, "point")?,
            None => nalgebra::Vector3::zeros(),
        };
        let n = match normal.filter(|n| !n.is_none()) {
            Some(n) => arrays::vector3(n, "normal")?,
            None => nalgebra::Vector3::z(),
        };
        let defaults = ContactParameters::default();
        let parameters = ContactParameters {
            stiffness: real(stiffness, "stiffness", defaults.stiffness)?,
            damping: real(damping, "damping", defaults.damping)?,
            friction_coefficient: real(friction, "friction", defaults.friction_coefficient)?,
            slip_velocity: real(slip_velocity, "slip_velocity", defaults.slip_velocity)?,
        };
        let plane = Plane::new(p0, n).map_err(sim_error)?;
        let contact = PlaneContact::new(model, &name, plane, parameters).map_err(sim_error)?;
        self.sim.set_contact(Some(contact)).map_err(sim_error)
    }

    /// Removes the plane contact (no-op without one): the arm moves in free space again.
    fn remove_contact(&mut self) -> PyResult<()> {
        self.sim.set_contact(None).map_err(sim_error)
    }

    /// The contact at the current state, as a dict (inactive, zeros, without a contact):
    ///
    /// * active (bool): the tool point penetrates the plane (δ > 0);
    /// * penetration (float): δ (m), positive inside the plane;
    /// * point (3,): the tool point, base frame;
    /// * velocity (3,): its velocity, base frame;
    /// * normal_force (float): f_n ≥ 0 (N);
    /// * force (3,): F_contact of eq. 4.49, the force that the tool exerts ON the environment,
    ///   base frame (N); the plane pushes on the tool with −force, so a tool pressing on a
    ///   plane of normal n reads force ≈ −f_n n.
    #[getter]
    fn contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        contact_dict(py, self.sim.contact_state())
    }

    /// Mounts a wrist force/torque sensor at frame `frame` (replacing any previous one), in
    /// series with the contact (§4.4.3): a massless spring–damper element carrying the
    /// contact wrench W, read with the first-order lag τ_s ḟ_s + f_s = W, τ_s = d_s/k_s. The
    /// filter starts in steady state at the current contact. Read it with `measure()`.
    ///
    /// Args:
    ///     frame: the sensor frame, name (or index); the wrench is taken about its origin.
    ///     stiffness: k_s (N/m, > 0; default 1e5).
    ///     damping: d_s (N·s/m, ≥ 0; default 100, τ_s = 1 ms; 0: no lag).
    ///     force_noise: standard deviation of the Gaussian noise on each force component (N,
    ///         ≥ 0; default 0).
    ///     moment_noise: the same on each moment component (N·m, ≥ 0; default 0).
    ///     seed: seed of the noise source (int ≥ 0; default 0).
    ///
    /// Raises:
    ///     OscError: unknown frame, wrong type, NaN/inf or a parameter out of range.
    #[pyo3(
        signature = (frame, *, stiffness = None, damping = None, force_noise = None, moment_noise = None, seed = None),
        text_signature = "(self, frame, *, stiffness=None, damping=None, force_noise=0.0, moment_noise=0.0, seed=0)"
    )]
    fn set_force_torque_sensor(
        &mut self,
        frame: &Bound<'_, PyAny>,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        force_noise: Option<&Bound<'_, PyAny>>,
        moment_noise: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let sensor = force_torque_sensor_arg(
            self.sim.model(),
            frame,
            [stiffness, damping, force_noise, moment_noise],
            seed,
        )?;
        self.sim
            .set_force_torque_sensor(Some(sensor))
            .map_err(sim_error)
    }

    /// Removes the force/torque sensor (no-op without one); `measure()` then has no wrench.
    fn remove_force_torque_sensor(&mut self) -> PyResult<()> {
        self.sim.set_force_torque_sensor(None).map_err(sim_error)
    }

    /// Sets the joint-encoder model (shared by every joint; the default is perfect encoders):
    /// q_meas = Q(q + n_q), Q(x) = r·round(x/r), n_q ~ N(0, σ_q²); q̇_meas = q̇ + n_v,
    /// n_v ~ N(0, σ_v²) (not quantised). The noise source is re-seeded, so the same seed gives
    /// the same sequence of readings.
    ///
    /// Args:
    ///     resolution: quantisation step r of the positions (rad or m, ≥ 0; None or 0: none).
    ///     position_noise: σ_q (≥ 0; default 0).
    ///     velocity_noise: σ_v (≥ 0; default 0).
    ///     seed: seed of the noise source (int ≥ 0; default 0).
    ///
    /// Raises:
    ///     OscError: wrong type, NaN/inf or a negative value.
    #[pyo3(
        signature = (*, resolution = None, position_noise = None, velocity_noise = None, seed = None),
        text_signature = "(self, *, resolution=None, position_noise=0.0, velocity_noise=0.0, seed=0)"
    )]
    fn set_encoders(
        &mut self,
        resolution: Option<&Bound<'_, PyAny>>,
        position_noise: Option<&Bound<'_, PyAny>>,
        velocity_noise: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let model = EncoderModel {
            resolution: real(resolution, "resolution", 0.0)?,
            position_noise: real(position_noise, "position_noise", 0.0)?,
            velocity_noise: real(velocity_noise, "velocity_noise", 0.0)?,
            seed: seed_arg(seed)?,
        };
        self.sim.set_encoders(model).map_err(sim_error)
    }

    /// Samples the sensors at the current state (new noise at every call).
    ///
    /// Returns:
    ///     dict with t (float, s), q (n,) and qd (n,) (the encoder readings) and, when a
    ///     force/torque sensor is mounted: wrench (6,), the sensor output [moment; force]
    ///     (moment first, N·m then N) about the sensor origin in the sensor axes (noise
    ///     included); wrench_base (6,), the same wrench in the base-frame axes (R_s·moment,
    ///     R_s·force, still about the sensor origin); wrench_rate (6,), ḟ_s [moment; force]
    ///     in the sensor axes (noise-free; zero without lag). In steady state wrench_base =
    ///     [(p_c − p_s) × F_contact; F_contact], F_contact the `contact` force.
    fn measure<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        readings_dict(py, &self.sim.measure().control_input())
    }
}
