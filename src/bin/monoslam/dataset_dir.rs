//! `monoslam track DIR` on a dataset folder: the library's [`monoslam::dataset::folder`] finds its
//! files (TUM RGB-D: `rgb.txt`; EuRoC ASL: `mav0/cam0/data.csv`, or `cam0/data.csv` inside
//! `mav0`) and reads them; this reads the files it names.

use crate::io::{Failure, bad_input, read_text};
use monoslam::dataset::folder::{self, Folder, Texts};
use std::path::{Path, PathBuf};

/// A dataset folder read.
pub struct Dataset {
    /// What the library made of it (its paths relative to the folder).
    pub folder: Folder,
    /// The folder.
    pub root: PathBuf,
    /// The texts read.
    pub texts: Texts,
}

impl Dataset {
    /// A path of the folder's plan as a file.
    pub fn path(&self, relative: &str) -> PathBuf {
        self.root.join(relative)
    }

    /// The images, in time order.
    pub fn images(&self) -> Vec<PathBuf> {
        self.folder.images.iter().map(|p| self.path(p)).collect()
    }
}

/// Reads the dataset in `dir`, or `None` when it is not one (a plain folder of images).
pub fn read_dataset(dir: &Path) -> Result<Option<Dataset>, Failure> {
    let exists = |p: &str| dir.join(p).is_file();
    let Some(plan) = folder::plan("", &exists) else {
        return Ok(None);
    };
    let read = |p: &Option<String>| p.as_ref().map(|p| read_text(&dir.join(p))).transpose();
    let texts = Texts {
        list: read_text(&dir.join(&plan.list))?,
        calibration: read(&plan.calibration)?,
        truth: read(&plan.truth)?,
        truth_sensor: read(&plan.truth_sensor)?,
        camera: read(&plan.camera)?,
    };
    // The library's messages name the plan's paths (relative to the folder): name the folder too.
    let folder = folder::read(&plan, &texts, &exists).map_err(|e| bad_input(format!("{}/{e}", dir.display())))?;
    Ok(Some(Dataset { folder, root: dir.to_path_buf(), texts }))
}
