//! The robot and world files of a run, kept with their content: genome files, manifests
//! and checkpoints store them, so that a genome replays the robot it was evolved with
//! whether or not the file has been edited since, and from whatever directory it is read.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use spikewalk_physics::world::{json, read_text, Scene, WorldError};

use crate::task::suite::{EvoGymEnv, EVOGYM_WORLDS};

/// An EvoGym JSON file as a run read it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoredFile {
    /// The path as the configuration names it.
    pub path: PathBuf,
    /// SHA-256 of `text`, in hex.
    pub sha256: String,
    /// The file's text, exactly as read.
    pub text: String,
}

impl StoredFile {
    /// Reads `path` (or the shipped copy of a file in `robots/`).
    pub fn read(path: &Path) -> Result<Self, WorldError> {
        let text = read_text(path)?;
        Ok(Self::from_text(path, text))
    }

    /// A stored file of `text` read from `path`.
    pub fn from_text(path: &Path, text: String) -> Self {
        StoredFile {
            path: path.to_path_buf(),
            sha256: sha256_hex(text.as_bytes()),
            text,
        }
    }

    /// Whether the file at `path` now differs from the stored copy: `None` when it reads
    /// the same, else what is different (missing, unreadable or changed).
    pub fn change_on_disk(&self) -> Option<String> {
        match read_text(&self.path) {
            Ok(text) if sha256_hex(text.as_bytes()) == self.sha256 => None,
            Ok(_) => Some(format!("{} has changed", self.path.display())),
            Err(WorldError::Io { source, .. }) => {
                Some(format!("{} cannot be read ({source})", self.path.display()))
            }
            Err(error) => Some(error.to_string()),
        }
    }
}

/// The world and robot files of a run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoredScene {
    /// The world file.
    pub world: StoredFile,
    /// The robot file.
    pub robot: StoredFile,
}

impl StoredScene {
    /// Reads both files.
    pub fn read(world: &Path, robot: &Path) -> Result<Self, WorldError> {
        Ok(StoredScene {
            world: StoredFile::read(world)?,
            robot: StoredFile::read(robot)?,
        })
    }

    /// The scene the stored texts describe, the robot's bounding box at `at`.
    pub fn scene(&self, at: (i64, i64)) -> Result<Scene, WorldError> {
        let world = json::parse_str(&self.world.text, &self.world.path)?;
        let robot = json::parse_str(&self.robot.text, &self.robot.path)?;
        Scene::assemble(&self.world.path, world, &self.robot.path, robot, at)
    }

    /// The scene of the EvoGym environment `env` the stored texts describe: the stored world
    /// file is the environment's, with the robot placed and the objects the environment adds
    /// in code (shipped, `worlds/evogym/`) put in as the environment puts them.
    pub fn task_scene(&self, env: &EvoGymEnv) -> Result<Scene, WorldError> {
        let world = json::parse_str(&self.world.text, &self.world.path)?;
        let robot = json::parse_str(&self.robot.text, &self.robot.path)?;
        env.assemble(
            Path::new(EVOGYM_WORLDS),
            (&self.world.path, world),
            (&self.robot.path, robot),
            (0, 0),
        )
    }

    /// Whether this scene was read from the files `world` and `robot`.
    pub fn names(&self, world: &Path, robot: &Path) -> bool {
        self.world.path == world && self.robot.path == robot
    }

    /// For each file that now differs from its stored copy, what is different.
    pub fn changes_on_disk(&self) -> Vec<String> {
        [&self.world, &self.robot]
            .into_iter()
            .filter_map(StoredFile::change_on_disk)
            .collect()
    }
}

/// SHA-256 of `bytes` as 64 lowercase hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_a_known_text() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn a_stored_scene_builds_the_same_scene_as_the_files() {
        let world = Path::new("robots/platform.json");
        let robot = Path::new("robots/ubot.json");
        let stored = StoredScene::read(world, robot).unwrap();
        assert_eq!(
            stored.scene((3, 1)).unwrap(),
            Scene::load(world, robot, (3, 1)).unwrap()
        );
        assert!(stored.changes_on_disk().is_empty());
    }

    #[test]
    fn an_edited_file_is_reported_as_changed() {
        let dir = std::env::temp_dir().join(format!("spikewalk-stored-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bot.json");
        std::fs::write(&path, read_text(Path::new("robots/ubot.json")).unwrap()).unwrap();
        let stored = StoredFile::read(&path).unwrap();
        assert_eq!(stored.change_on_disk(), None);
        std::fs::write(&path, "{}").unwrap();
        assert!(stored.change_on_disk().unwrap().contains("has changed"));
        std::fs::remove_file(&path).unwrap();
        assert!(stored.change_on_disk().unwrap().contains("cannot be read"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
