//! The chair of an episode: its surface (for the cameras) and its rigid body (for
//! the physics), from a procedural spec or a mesh file placed on the floor at the
//! origin ([`crate::scene::load_chair_mesh`]).

use std::path::PathBuf;

use geometry::chair::Chair;
use geometry::{ChairKind, ChairSpec, TriMesh};

use crate::physics::chair_body::{ChairBody, ChairMass};

/// Where an episode's chair comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ChairSource {
    Procedural(ChairSpec),
    Mesh(PathBuf),
}

impl std::fmt::Display for ChairSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ChairSource::Procedural(s) => write!(f, "{s}"),
            ChairSource::Mesh(p) => write!(f, "{}", p.display()),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ChairLoadError {
    #[error("chair {name}: {message}")]
    Mesh { name: String, message: String },
    #[error("chair {name}: rigid body: {message}")]
    Body { name: String, message: String },
}

/// A chair standing in the cell.
#[derive(Debug, Clone)]
pub struct WorldChair {
    pub name: String,
    /// The procedural kind; `None` for a mesh.
    pub kind: Option<ChairKind>,
    pub mesh: TriMesh,
    pub body: ChairBody,
}

impl WorldChair {
    /// `mass` kg (DESIGN.md: a 6 kg chair by default).
    pub fn load(source: &ChairSource, mass: f64) -> Result<WorldChair, ChairLoadError> {
        let name = source.to_string();
        match source {
            ChairSource::Procedural(spec) => {
                let chair = Chair::generate(spec.kind, spec.seed);
                let body = ChairBody::from_chair(&chair, ChairMass::Total(mass))
                    .map_err(|e| ChairLoadError::Body { name: name.clone(), message: e.to_string() })?;
                Ok(WorldChair { name, kind: Some(spec.kind), mesh: chair.mesh(), body })
            }
            ChairSource::Mesh(path) => {
                let (mesh, _shift) =
                    crate::scene::load_chair_mesh(path).map_err(|e| ChairLoadError::Mesh { name: name.clone(), message: e.to_string() })?;
                let body = ChairBody::from_mesh(&mesh, ChairMass::Total(mass))
                    .map_err(|e| ChairLoadError::Body { name: name.clone(), message: e.to_string() })?;
                Ok(WorldChair { name, kind: None, mesh, body })
            }
        }
    }
}
