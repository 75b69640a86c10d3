//! The transparent media a ray is inside: a small stack of materials (innermost last) with
//! their indices of refraction, carried by every ray's state.

/// Deepest nesting of transparent media tracked along a ray (ice in water in a glass is three;
/// kept small because every ray's state carries the stack and is copied with it).
pub(super) const MAX_MEDIA: usize = 4;

/// The transparent media a ray is inside, innermost last.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Media {
    pub(super) materials: [u32; MAX_MEDIA],
    iors: [f32; MAX_MEDIA],
    pub(super) len: u32,
}

impl Media {
    /// The material whose volume the ray is in, innermost.
    pub(super) fn current(&self) -> Option<u32> {
        (self.len > 0).then(|| self.materials[self.len as usize - 1])
    }

    pub(super) fn current_ior(&self) -> f32 {
        if self.len == 0 {
            1.0
        } else {
            self.iors[self.len as usize - 1]
        }
    }

    pub(super) fn push(&mut self, material: u32, ior: f32) {
        if (self.len as usize) < MAX_MEDIA {
            self.materials[self.len as usize] = material;
            self.iors[self.len as usize] = ior;
            self.len += 1;
        }
    }

    /// The media after leaving `material` (removing its innermost entry, if present).
    pub(super) fn without(&self, material: u32) -> Media {
        let mut out = *self;
        let len = self.len as usize;
        if let Some(i) = (0..len).rev().find(|&i| self.materials[i] == material) {
            out.materials.copy_within(i + 1..len, i);
            out.iors.copy_within(i + 1..len, i);
            out.len -= 1;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn media_stack_tracks_nesting() {
        let mut m = Media::default();
        assert_eq!(m.current_ior(), 1.0);
        m.push(3, 1.5);
        m.push(7, 1.33);
        assert_eq!(m.current_ior(), 1.33);
        let out = m.without(7);
        assert_eq!(out.current_ior(), 1.5);
        assert_eq!(
            m.without(3).current_ior(),
            1.33,
            "leaving an outer medium keeps the inner one"
        );
        assert_eq!(out.without(3).current_ior(), 1.0);
        assert_eq!(Media::default().without(9).len, 0);
    }
}
