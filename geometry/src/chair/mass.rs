//! Mass properties of a union of parts (overlaps counted twice; see the module docs).

use super::Part;
use nalgebra::{Matrix3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// Mass (kg), centre of mass in W, and inertia tensor about the centre of mass
/// expressed in W's axes (kg·m²).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct MassProperties {
    pub mass: f64,
    pub com: Point3<f64>,
    pub inertia_W: Matrix3<f64>,
}

pub(super) fn of_parts(parts: &[Part], density: f64) -> MassProperties {
    let masses: Vec<f64> = parts.iter().map(|p| density * p.shape.volume()).collect();
    let mass: f64 = masses.iter().sum();
    let com = if mass > 0.0 {
        Point3::from(
            parts
                .iter()
                .zip(&masses)
                .map(|(p, m)| p.X_WP.translation.vector * *m)
                .sum::<Vector3<f64>>()
                / mass,
        )
    } else {
        Point3::origin()
    };
    let mut inertia = Matrix3::zeros();
    for (p, m) in parts.iter().zip(&masses) {
        let R = p.X_WP.rotation.to_rotation_matrix();
        let I_local = p.shape.unit_inertia() * *m;
        let I_rot = R.matrix() * I_local * R.matrix().transpose();
        // Parallel-axis theorem to the chair's centre of mass.
        let d = p.X_WP.translation.vector - com.coords;
        let shift = (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * *m;
        inertia += I_rot + shift;
    }
    MassProperties { mass, com, inertia_W: inertia }
}
