//! Polygon faces of OBJ and PLY files as triangles.

/// Appends the triangles of a polygon with corners `corners` (in order, counter-clockwise seen from the
/// front) as a fan from the first corner: exact for the convex polygons (quads, mostly) that scans and
/// modelling tools export, and it keeps the polygon's orientation. Returns the number of triangles added.
pub(crate) fn push_fan<T: Copy>(corners: &[T], indices: &mut Vec<T>) -> usize {
    let Some((&first, rest)) = corners.split_first() else {
        return 0;
    };
    for pair in rest.windows(2) {
        indices.extend_from_slice(&[first, pair[0], pair[1]]);
    }
    rest.len().saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::push_fan;

    #[test]
    fn quad_and_pentagon_become_fans_with_the_same_orientation() {
        let mut out = Vec::new();
        assert_eq!(push_fan(&[0, 1, 2, 3], &mut out), 2);
        assert_eq!(out, vec![0, 1, 2, 0, 2, 3]);
        out.clear();
        assert_eq!(push_fan(&[5, 6, 7, 8, 9], &mut out), 3);
        assert_eq!(out, vec![5, 6, 7, 5, 7, 8, 5, 8, 9]);
        assert_eq!(push_fan(&[1, 2], &mut out), 0);
        assert_eq!(push_fan(&[] as &[u32], &mut out), 0);
    }
}
