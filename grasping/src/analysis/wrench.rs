//! Contact wrenches of hard-finger contacts with a linearised friction cone.

use nalgebra::{Point3, Vector3, Vector6};

use super::ContactModel;

/// Number of edges of the friction pyramid that replaces each friction cone.
pub const FRICTION_PYRAMID_SIDES: usize = 8;

/// A 6-D wrench `(force, torque / r)`.
pub type Wrench = Vector6<f64>;

/// A point contact on the object: position and the object's OUTWARD unit normal.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    pub p: Point3<f64>,
    pub n: Vector3<f64>,
}

/// Two unit vectors spanning the plane orthogonal to the unit vector `n`.
pub fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    // Pick the world axis least aligned with n, so the cross product is well conditioned.
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vector3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let t1 = n.cross(&a).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// The `FRICTION_PYRAMID_SIDES` edge forces of a contact's friction pyramid, each
/// with unit normal component pushing INTO the object: `f_j = -n + mu (cos a_j t1 + sin a_j t2)`.
pub fn pyramid_forces(contact: &Contact, mu: f64) -> [Vector3<f64>; FRICTION_PYRAMID_SIDES] {
    let n = contact.n.normalize();
    let (t1, t2) = tangent_basis(&n);
    std::array::from_fn(|j| {
        let a = 2.0 * std::f64::consts::PI * j as f64 / FRICTION_PYRAMID_SIDES as f64;
        -n + mu * (a.cos() * t1 + a.sin() * t2)
    })
}

/// The wrenches `(f, (p - com) × f / r)` of one contact's pyramid edges.
pub fn contact_wrenches(contact: &Contact, model: &ContactModel) -> [Wrench; FRICTION_PYRAMID_SIDES] {
    let d = contact.p - model.com;
    let forces = pyramid_forces(contact, model.mu);
    std::array::from_fn(|j| {
        let f = forces[j];
        let tau = d.cross(&f) / model.r;
        Wrench::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    })
}

/// All wrenches of a grasp (8 per contact), the point set whose hull is `W_L1`.
pub fn grasp_wrenches(contacts: &[Contact], model: &ContactModel) -> Vec<Wrench> {
    contacts.iter().flat_map(|c| contact_wrenches(c, model)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pyramid_edges_have_unit_normal_part_and_mu_tangent() {
        let c = Contact { p: Point3::new(0.3, -0.2, 0.5), n: Vector3::new(1.0, 2.0, -0.5).normalize() };
        for f in pyramid_forces(&c, 0.8) {
            assert!((f.dot(&c.n) + 1.0).abs() < 1e-12, "normal part must be -1");
            let t = f + c.n;
            assert!((t.norm() - 0.8).abs() < 1e-12, "tangent part must be mu");
        }
    }

    #[test]
    fn torque_is_moment_about_com_over_r() {
        let model = ContactModel { mu: 0.0, com: Point3::new(0.0, 0.0, 1.0), r: 2.0 };
        let c = Contact { p: Point3::new(1.0, 0.0, 1.0), n: Vector3::new(0.0, 1.0, 0.0) };
        let w = contact_wrenches(&c, &model)[0];
        // f = (0,-1,0), d = (1,0,0): d x f = (0,0,-1), / r = -0.5
        assert!((w - Wrench::new(0.0, -1.0, 0.0, 0.0, 0.0, -0.5)).norm() < 1e-12);
    }
}
