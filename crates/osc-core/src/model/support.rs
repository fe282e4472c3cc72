//! The supports of a kinematic tree: for each body, the bodies on the path from the base to it
//! (itself included, in increasing order), stored so that a chain costs O(n) memory, not the
//! O(n²) of one vector per body.
//!
//! The paths live in one flat buffer. Body i's path is its parent's path followed by i; when
//! the parent's path ends the buffer (nothing was appended after it), i is appended in place
//! and the two paths share storage, otherwise the parent's path is copied first. A chain is
//! then one buffer [0, 1, …, n − 1]; each branch point costs one copy of a path.

/// Base-to-body paths of a tree (module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Supports {
    flat: Vec<usize>,
    /// (start, length) of body i's path in `flat`.
    spans: Vec<(usize, usize)>,
}

impl Supports {
    /// The supports of the tree `parents` (parents[i] < i).
    pub(crate) fn new(parents: &[Option<usize>]) -> Self {
        let mut flat: Vec<usize> = Vec::with_capacity(parents.len());
        let mut spans = Vec::with_capacity(parents.len());
        for (i, parent) in parents.iter().enumerate() {
            let span = match *parent {
                None => (flat.len(), 1),
                Some(p) => {
                    let (start, len) = spans[p];
                    if start + len == flat.len() {
                        (start, len + 1)
                    } else {
                        let copy = flat.len();
                        flat.extend_from_within(start..start + len);
                        (copy, len + 1)
                    }
                }
            };
            flat.push(i);
            spans.push(span);
        }
        Self { flat, spans }
    }

    /// The path from the base to body i.
    #[inline]
    pub(crate) fn of(&self, i: usize) -> &[usize] {
        let (start, len) = self.spans[i];
        &self.flat[start..start + len]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_of_a_chain_a_branching_tree_and_a_forest() {
        let chain = Supports::new(&[None, Some(0), Some(1), Some(2)]);
        assert_eq!(chain.of(3), &[0, 1, 2, 3]);
        assert_eq!(chain.of(1), &[0, 1]);
        assert_eq!(chain.flat.len(), 4, "a chain shares one buffer");
        //      0
        //     / \
        //    1   3
        //    |   |
        //    2   4 — 5
        let tree = Supports::new(&[None, Some(0), Some(1), Some(0), Some(3), Some(4)]);
        assert_eq!(tree.of(2), &[0, 1, 2]);
        assert_eq!(tree.of(3), &[0, 3]);
        assert_eq!(tree.of(5), &[0, 3, 4, 5]);
        let forest = Supports::new(&[None, None, Some(0), Some(1)]);
        assert_eq!(forest.of(2), &[0, 2]);
        assert_eq!(forest.of(3), &[1, 3]);
        assert_eq!(forest.of(1), &[1]);
    }
}
