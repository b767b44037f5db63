//! The dual grasp of DESIGN.md §6:
//! `{"q", "v1", "epsilon", "arms": [ARM, ARM]}`,
//! `ARM = {"arm": "a"|"b"|null, "position": [x,y,z], "rotation": rows, "contacts": [...]}`,
//! the rotation's columns being the TCP's x, y, z axes in W.

use crate::cell::ArmId;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

#[derive(Debug, thiserror::Error)]
pub enum GraspError {
    #[error("{source_name}: not a dual grasp: {message}")]
    Parse { source_name: String, message: String },
    #[error("{source_name}: grasp {index}: {message}")]
    Invalid { source_name: String, index: usize, message: String },
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Contact {
    pub p: [f64; 3],
    pub n: [f64; 3],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ArmGrasp {
    #[serde(default)]
    pub arm: Option<ArmId>,
    pub position: [f64; 3],
    pub rotation: [[f64; 3]; 3],
    #[serde(default)]
    pub contacts: Vec<Contact>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DualGrasp {
    #[serde(default)]
    pub q: f64,
    #[serde(default)]
    pub v1: f64,
    #[serde(default)]
    pub epsilon: f64,
    pub arms: [ArmGrasp; 2],
}

impl ArmGrasp {
    /// `X_WT` (validated: finite, rotation orthonormal with det +1 to 1e-6).
    pub fn pose(&self) -> Result<Isometry3<f64>, String> {
        if self.position.iter().chain(self.rotation.iter().flatten()).any(|v| !v.is_finite()) {
            return Err("non-finite number in position or rotation".into());
        }
        let r = Matrix3::from_fn(|i, j| self.rotation[i][j]);
        let err = (r.transpose() * r - Matrix3::identity()).amax();
        if err > 1e-6 || (r.determinant() - 1.0).abs() > 1e-6 {
            return Err(format!("rotation is not a proper rotation matrix (|RᵀR - I| = {err:.2e}, det = {:.6})", r.determinant()));
        }
        let rot = Rotation3::from_matrix_unchecked(r); // validated orthonormal above
        Ok(Isometry3::from_parts(Translation3::new(self.position[0], self.position[1], self.position[2]), UnitQuaternion::from_rotation_matrix(&rot)))
    }

    pub fn from_pose(X_WT: &Isometry3<f64>, arm: Option<ArmId>) -> ArmGrasp {
        let r = X_WT.rotation.to_rotation_matrix().into_inner();
        let p = X_WT.translation.vector;
        ArmGrasp { arm, position: [p.x, p.y, p.z], rotation: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])), contacts: vec![] }
    }
}

impl DualGrasp {
    /// Parse a dual grasp, or pick grasp `index` from `{"grasps": [...]}` (detect
    /// output) or from `{"templates": [{"grasps": [...]}]}` (show-db output, first
    /// template). `source_name` names the input in errors.
    pub fn from_json_str(text: &str, index: usize, source_name: &str) -> Result<DualGrasp, GraspError> {
        let perr = |m: String| GraspError::Parse { source_name: source_name.to_string(), message: m };
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| perr(e.to_string()))?;
        let g = if v.get("arms").is_some() {
            v
        } else {
            let list = v
                .get("grasps")
                .or_else(|| v.get("templates").and_then(|t| t.get(0)).and_then(|t| t.get("grasps")))
                .and_then(|g| g.as_array())
                .ok_or_else(|| perr("expected an object with \"arms\", \"grasps\" or \"templates\"".into()))?;
            list.get(index).cloned().ok_or_else(|| perr(format!("grasp index {index} out of range (list has {})", list.len())))?
        };
        let d: DualGrasp = serde_json::from_value(g).map_err(|e| perr(e.to_string()))?;
        for (i, a) in d.arms.iter().enumerate() {
            a.pose().map_err(|m| GraspError::Invalid { source_name: source_name.to_string(), index: i, message: m })?;
        }
        if let (Some(a), Some(b)) = (d.arms[0].arm, d.arms[1].arm) {
            if a == b {
                return Err(GraspError::Invalid { source_name: source_name.to_string(), index: 1, message: format!("both grasps name arm {}", a.name()) });
            }
        }
        Ok(d)
    }

    /// Every dual grasp of the input: one object, `{"grasps": [...]}`, or all
    /// templates' grasps of show-db output (in order).
    pub fn all_from_json_str(text: &str, source_name: &str) -> Result<Vec<DualGrasp>, GraspError> {
        let perr = |m: String| GraspError::Parse { source_name: source_name.to_string(), message: m };
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| perr(e.to_string()))?;
        let mut items = Vec::new();
        if v.get("arms").is_some() {
            items.push(v);
        } else if let Some(g) = v.get("grasps").and_then(|g| g.as_array()) {
            items.extend(g.iter().cloned());
        } else if let Some(ts) = v.get("templates").and_then(|t| t.as_array()) {
            for t in ts {
                items.extend(t.get("grasps").and_then(|g| g.as_array()).into_iter().flatten().cloned());
            }
        } else {
            return Err(perr("expected an object with \"arms\", \"grasps\" or \"templates\"".into()));
        }
        items.iter().map(|g| DualGrasp::from_json_str(&g.to_string(), 0, source_name)).collect()
    }

    pub fn poses(&self) -> [Isometry3<f64>; 2] {
        [self.arms[0].pose().expect("validated"), self.arms[1].pose().expect("validated")]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = r#"{"q": 1.2, "v1": 0.1, "epsilon": 0.01, "arms": [
      {"arm": null, "position": [0.3, 0.0, 0.45], "rotation": [[0,0,-1],[0,1,0],[1,0,0]], "contacts": [{"p": [0.3, 0.05, 0.45], "n": [0, 1, 0]}]},
      {"arm": "b", "position": [0.0, -0.3, 0.45], "rotation": [[1,0,0],[0,0,1],[0,-1,0]], "contacts": []}]}"#;

    #[test]
    fn parses_design_shape_and_wrappers() {
        let d = DualGrasp::from_json_str(ONE, 0, "t").unwrap();
        assert_eq!(d.arms[1].arm, Some(ArmId::B));
        let x = d.arms[0].pose().unwrap();
        // Column z of the rotation is the approach axis.
        assert!((x.rotation * nalgebra::Vector3::z() - nalgebra::Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
        let wrapped = format!("{{\"grasps\": [{ONE}]}}");
        let db = format!("{{\"templates\": [{{\"name\": \"t\", \"grasps\": [{ONE}, {ONE}]}}, {{\"grasps\": [{ONE}]}}]}}");
        assert_eq!(DualGrasp::all_from_json_str(&db, "db").unwrap().len(), 3);
        assert!(DualGrasp::from_json_str(&wrapped, 0, "t").is_ok());
        let e = DualGrasp::from_json_str(&wrapped, 3, "w.json").unwrap_err().to_string();
        assert_eq!(e, "w.json: not a dual grasp: grasp index 3 out of range (list has 1)");
    }

    #[test]
    fn bad_rotations_and_garbage_are_errors() {
        let bad = ONE.replace("[[0,0,-1],[0,1,0],[1,0,0]]", "[[1,0,0],[0,1,0],[0,0,-1]]");
        let e = DualGrasp::from_json_str(&bad, 0, "g.json").unwrap_err().to_string();
        assert!(e.starts_with("g.json: grasp 0: rotation is not a proper rotation"), "{e}");
        assert!(DualGrasp::from_json_str("{", 0, "g.json").unwrap_err().to_string().starts_with("g.json: not a dual grasp"));
    }
}
