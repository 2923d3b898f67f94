//! Model blocks: the quasi-motorcycle (QM) substructures and the DSS framework `G0, G1, G2`
//! (`qm`); component substructures, a structural model partitioned at its interface DOFs
//! (`structure`); the servo-hydraulic transfer system of the virtual RTHS benchmark
//! (`servo_hydraulic`); [`PlantKind`], which of them a scenario's DSS is built on.

mod qm;
pub mod servo_hydraulic;
mod structure;

pub use qm::{QmBlocks, QmParams};
pub(crate) use structure::matrix as structure_matrix;
pub use structure::{
    InterfaceKinematics, PartitionedStructure, SpecimenShare, StructureConfig, dss_blocks_of,
};

use serde::{Deserialize, Serialize};

/// Which plant a scenario designs for (`plant = "qm" | "tf" | "components"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantKind {
    /// The quasi-motorcycle rig of Sec. II-B, parameters in `[rig]`.
    #[default]
    Qm,
    /// A general DSS given as transfer-function matrices in `[tf]`.
    Tf,
    /// A DSS assembled from component substructures in `[components]`.
    Components,
}

impl PlantKind {
    /// The name a scenario file gives (`plant = "qm"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Qm => "qm",
            Self::Tf => "tf",
            Self::Components => "components",
        }
    }

    /// What the plant is, for messages (`QM rig`).
    pub fn description(self) -> &'static str {
        match self {
            Self::Qm => "QM rig",
            Self::Tf => "transfer-function plant",
            Self::Components => "component plant",
        }
    }
}
