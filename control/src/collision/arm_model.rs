//! An arm's collision solids in parry form, posed in the world.

use crate::cell::{ArmId, X_WB};
use crate::kinematics::urdf_chain::{ur10_chain, ChainError, SerialChain, Solid};
use crate::kinematics::Joints;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};

/// One solid of the arm.
#[derive(Clone)]
pub struct ArmSolid {
    pub link: String,
    pub chain_link: usize,
    /// Solid in its chain link, including the turn from URDF's z-axis cylinders to
    /// parry's y-axis cylinders.
    pub X_LS: Isometry3<f64>,
    pub shape: SharedShape,
    /// Links bolted to the floor (the base) are not checked against it.
    pub touches_floor: bool,
}

/// The arm's chain and solids, and the base pose of one arm of the cell.
#[derive(Clone)]
pub struct ArmModel {
    pub arm: ArmId,
    pub X_WB: Isometry3<f64>,
    pub chain: SerialChain,
    pub solids: Vec<ArmSolid>,
}

/// Links that sit on the floor by construction.
const FLOOR_LINKS: [&str; 1] = ["base_link"];

impl ArmModel {
    /// The bundled UR10 + 2F-140 (open) for `arm`.
    pub fn ur10(arm: ArmId) -> Result<ArmModel, ChainError> {
        Ok(Self::from_chain(arm, X_WB(arm), ur10_chain("tcp")?))
    }

    pub fn from_chain(arm: ArmId, X_WB: Isometry3<f64>, chain: SerialChain) -> ArmModel {
        let y_to_z = Isometry3::from_parts(Default::default(), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2));
        let solids = chain
            .solids
            .iter()
            .map(|s| {
                let (shape, fix) = match s.solid {
                    Solid::Cuboid { half_extents } => (SharedShape::new(Cuboid::new(half_extents)), Isometry3::identity()),
                    Solid::Cylinder { radius, half_height } => (SharedShape::new(Cylinder::new(half_height, radius)), y_to_z),
                    Solid::Sphere { radius } => (SharedShape::new(Ball::new(radius)), Isometry3::identity()),
                    Solid::Capsule { radius, half_height } => (SharedShape::new(Capsule::new_z(half_height, radius)), Isometry3::identity()),
                };
                ArmSolid {
                    link: s.link.clone(),
                    chain_link: s.chain_link,
                    X_LS: s.X_LS * fix,
                    shape,
                    touches_floor: FLOOR_LINKS.contains(&s.link.as_str()),
                }
            })
            .collect();
        ArmModel { arm, X_WB, chain, solids }
    }

    /// World pose of every solid at `q`.
    pub fn posed(&self, q: &Joints) -> Vec<Isometry3<f64>> {
        let links = self.chain.link_poses(q).expect("UR chain has 6 joints");
        self.solids.iter().map(|s| self.X_WB * links[s.chain_link] * s.X_LS).collect()
    }
}
