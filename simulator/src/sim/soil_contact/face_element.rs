//! The face's one elasto-plastic element: the force its strips and flanks can carry
//! ([`Passive`]) mobilised over the length j_m along the rails, like a node's bristle, with the
//! strips' vertical reaction as a friction on the foot (see [`face`](super::face)).

use super::face::Passive;

/// The face's mobilised force: state of the elasto-plastic element.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaceState {
    /// Force on the foot along X [N] (positive: the soil behind pushes the foot forward).
    pub force: f64,
    /// Stiffness last step [N/m].
    pub stiffness: f64,
    /// The wedge's vertical reaction applied last step [N, up].
    pub vertical: f64,
}

/// What the face does this step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FaceForce {
    /// Force along X [N].
    pub x: f64,
    /// The wedge's vertical reaction on the foot, up [N].
    pub z: f64,
    /// The mobilised parts (same fraction of each) [N]; the depth and rake of the face.
    pub passive: Passive,
    /// Stored energy P²/(2 k_f) [J].
    pub energy: f64,
    /// The explicit coupling's bound k_f Δx²/2, and the vertical reaction's work over a step
    /// its motion turned [J].
    pub slack: f64,
    /// The vertical reaction's part of `slack` [J].
    pub vertical_slack: f64,
}

impl FaceState {
    /// The sign of the face the element works on when the foot moves by `dx` [m]: the face
    /// that carries the force unloads along its own stiffness; an unloaded element loads the
    /// face the motion pushes into (the rear one, +1, when moving back).
    pub fn loaded_side(&self, dx: f64) -> f64 {
        if self.force != 0.0 {
            self.force.signum()
        } else if dx != 0.0 {
            -dx.signum()
        } else {
            1.0
        }
    }

    /// Advances the element by the foot's displacement (dx, dz) [m]. `capacity(s)` gives the
    /// passive forces on the face a soil force of sign `s` acts on (s > 0: the rear face).
    ///
    /// The element is a spring-slider along the rails; the wedge's vertical reaction |P| v is
    /// the soil's friction on the face and acts only while it opposes the foot's vertical
    /// motion, so it never does positive work (but for the step a reversal takes, in ε).
    pub fn update(
        &mut self,
        (dx, dz): (f64, f64),
        mobilisation: f64,
        capacity: impl Fn(f64) -> Passive,
    ) -> FaceForce {
        let s = self.loaded_side(dx);
        let mut passive = capacity(s);
        let k = passive.total() / mobilisation;
        // The step's displacement loads the element at the stiffness it had (see the nodes').
        let k_step = if self.stiffness > 0.0 { self.stiffness } else { k };
        let along = dx;
        let trial = self.force - k_step * along;
        if trial.signum() != s && trial != 0.0 {
            // Unloaded past zero onto the other face: its capacity bounds the force.
            passive = capacity(-s);
        }
        let cap = passive.total();
        self.force = trial.clamp(-cap, cap);
        if k < k_step {
            // Softer: the elastic displacement P/k stays, so the energy falls with k.
            self.force *= k / k_step;
        }
        self.stiffness = k;
        let fraction = if cap > 0.0 { self.force.abs() / cap } else { 0.0 };
        // The wedge's vertical reaction is the soil's friction on the face: it acts while it
        // opposes the foot's vertical motion (a friction does no positive work).
        let previous_vertical = self.vertical;
        let reaction = fraction * passive.vertical;
        let vertical = if reaction * dz <= 0.0 { reaction } else { 0.0 };
        self.vertical = vertical;

        // The reaction applied over this step may have met the foot moving with it.
        let vertical_slack = (previous_vertical * dz).max(0.0);
        FaceForce {
            x: self.force,
            z: vertical,
            passive: Passive {
                fd: passive.fd * fraction,
                fa: passive.fa * fraction,
                ff: passive.ff * fraction,
                vertical,
                ..passive
            },
            energy: if k > 0.0 {
                self.force * self.force / (2.0 * k)
            } else {
                0.0
            },
            slack: 0.5 * k_step * along * along + vertical_slack,
            vertical_slack,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        // Passivity of the face alone, under any motion and any capacity history (a face
        // whose depth and surface change from step to step): the work its force does on the
        // foot, the force of each step applied over the next displacement, never exceeds the
        // energy it stores plus the coupling's bound Σ slack.
        #[test]
        fn the_face_never_returns_more_than_it_stored(
            steps in proptest::collection::vec(
                (-2e-4f64..2e-4, -1e-4f64..1e-4, 0.0f64..3.0, 0.0f64..3.0, -3.0f64..3.0), 1..300),
        ) {
            let mut face = FaceState::default();
            let (mut work, mut slack, mut prev) = (0.0, 0.0, (0.0, 0.0));
            for (dx, dz, rear, front, incline) in steps {
                work += prev.0 * dx + prev.1 * dz;
                let capacity = |s: f64| {
                    let fd = if s > 0.0 { rear } else { front };
                    Passive { fd, vertical: incline * fd, depth: 0.01, ..Passive::default() }
                };
                let out = face.update((dx, dz), 2e-3, capacity);
                slack += out.slack;
                prev = (out.x, out.z);
                prop_assert!(work + out.energy <= slack + 1e-12, "{work} + {} > {slack}", out.energy);
            }
        }
    }
}
