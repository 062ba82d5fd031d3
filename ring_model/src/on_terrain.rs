//! How a tire model meets a deformable terrain: at the start of each integrator step the
//! integrator asks a [`PatchSource`] for the soil patch under the belt ([`NoSoil`]: none;
//! [`WheelOnTerrain`]: the patch one wheel presses into a [`DeformableTerrain`]). Above both
//! [`crate::model`] (which uses the patch) and [`crate::deformable`] (which knows nothing of the
//! model).

use crate::deformable::{BeltPose, DeformableTerrain, SoilPatch};
use crate::model::{BeltState, RimState, TireModel};

/// What an integrator asks at the start of each of its steps: the soil patch under the belt,
/// if the model runs on a deformable terrain.
pub trait PatchSource {
    /// The patch for the belt state `s` and rim `rim` (C frame) at the start of a step.
    fn begin_step(&mut self, model: &TireModel, s: &BeltState, rim: &RimState) -> Option<SoilPatch>;

    /// The last patch solved, if any.
    fn last_patch(&self) -> Option<SoilPatch> {
        None
    }
}

/// No deformable terrain: the surface is what the [`crate::terrain::Terrain`] says.
pub struct NoSoil;

impl PatchSource for NoSoil {
    #[inline(always)]
    fn begin_step(&mut self, _: &TireModel, _: &BeltState, _: &RimState) -> Option<SoilPatch> {
        None
    }
}

/// A wheel on a deformable terrain: the terrain, and where the wheel's C frame lies in the
/// terrain's global frame (its origin and heading).
pub struct WheelOnTerrain<'a> {
    /// The terrain.
    pub terrain: &'a mut DeformableTerrain,
    /// Global x, y of the C frame's origin, m.
    pub origin: [f64; 2],
    /// Heading of the C frame's x axis, rad.
    pub heading: f64,
    /// The last patch solved (outputs such as the rut depth).
    pub last: SoilPatch,
}

impl<'a> WheelOnTerrain<'a> {
    /// A wheel whose C frame has its origin at global `origin` with heading `heading`.
    pub fn new(terrain: &'a mut DeformableTerrain, origin: [f64; 2], heading: f64) -> Self {
        Self {
            terrain,
            origin,
            heading,
            last: SoilPatch::default(),
        }
    }
}

impl PatchSource for WheelOnTerrain<'_> {
    fn begin_step(&mut self, model: &TireModel, s: &BeltState, rim: &RimState) -> Option<SoilPatch> {
        let tire = model.on_soil_tire()?;
        let (sn, cs) = self.heading.sin_cos();
        let (x, y) = (rim.x + s.dx, rim.y + s.dy);
        let pose = BeltPose {
            centre: [
                self.origin[0] + x * cs - y * sn,
                self.origin[1] + x * sn + y * cs,
                rim.z + s.dz,
            ],
            heading: [cs, sn],
            forward_speed: rim.vx,
        };
        self.last = self.terrain.press(&tire, &pose);
        Some(self.last)
    }

    fn last_patch(&self) -> Option<SoilPatch> {
        Some(self.last)
    }
}
