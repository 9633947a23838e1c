//! Native file dialogs (rfd, through the XDG desktop portal) on a background thread, so the
//! UI keeps drawing while a dialog is open. Where no portal answers (a bare X server, a
//! container) the dialog returns nothing and the caller keeps its typed-path fallback.

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, TryRecvError};

/// What a dialog was opened for; the answer comes back with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// A volume file.
    OpenVolume,
    /// A folder of DICOM slices.
    OpenDicomFolder,
    /// A preset to open or import.
    OpenPreset,
    /// Where to save or export the preset.
    SavePreset,
    /// Where to write an export (view PNG, table).
    ExportPath,
    /// An environment map (Radiance `.hdr` or PNG) to light the view by.
    OpenEnvironment,
    /// A label map (segmentation) to draw with the volume.
    OpenLabels,
}

impl Purpose {
    fn dialog(self) -> rfd::FileDialog {
        let dialog = rfd::FileDialog::new();
        match self {
            Self::OpenVolume => dialog.set_title("Open a volume").add_filter(
                "Volumes",
                &[
                    "nrrd", "nhdr", "mha", "mhd", "nii", "gz", "dcm", "tif", "tiff",
                ],
            ),
            Self::OpenDicomFolder => dialog.set_title("Open a folder of DICOM or TIFF slices"),
            Self::OpenPreset => dialog
                .set_title("Open or import a preset")
                .add_filter("Presets", &["json", "xml", "tfi", "itf", "1dt"]),
            Self::SavePreset => dialog.set_title("Save or export the preset"),
            Self::ExportPath => dialog.set_title("Export to"),
            Self::OpenEnvironment => dialog
                .set_title("Open an environment map")
                .add_filter("Equirectangular maps", &["hdr", "png"]),
            Self::OpenLabels => dialog.set_title("Open a label map").add_filter(
                "Label maps",
                &["nii", "gz", "nrrd", "nhdr", "mha", "mhd", "tif", "tiff"],
            ),
        }
    }
}

/// At most one native dialog at a time, answered on a later frame.
#[derive(Default)]
pub struct FileDialogs {
    pending: Option<(Purpose, Receiver<Option<PathBuf>>)>,
}

impl FileDialogs {
    /// Whether a dialog is open.
    pub fn is_open(&self) -> bool {
        self.pending.is_some()
    }

    /// Opens a dialog for `purpose` unless one is open already; the UI is repainted when it
    /// is answered.
    pub fn open(&mut self, ctx: &egui::Context, purpose: Purpose) {
        if self.pending.is_some() {
            return;
        }
        let (sender, receiver) = std::sync::mpsc::channel();
        let ctx = ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("voltf-file-dialog".to_owned())
            .spawn(move || {
                let dialog = purpose.dialog();
                let path = match purpose {
                    Purpose::OpenVolume
                    | Purpose::OpenPreset
                    | Purpose::OpenEnvironment
                    | Purpose::OpenLabels => dialog.pick_file(),
                    Purpose::OpenDicomFolder => dialog.pick_folder(),
                    Purpose::SavePreset | Purpose::ExportPath => dialog.save_file(),
                };
                let _ = sender.send(path);
                ctx.request_repaint();
            });
        if spawned.is_ok() {
            self.pending = Some((purpose, receiver));
        }
    }

    /// The answer, once: `Some((purpose, Some(path)))` when a path was chosen, `Some((purpose,
    /// None))` when the dialog was cancelled or no portal answered.
    pub fn poll(&mut self) -> Option<(Purpose, Option<PathBuf>)> {
        let (purpose, receiver) = self.pending.as_ref()?;
        let purpose = *purpose;
        let answer = match receiver.try_recv() {
            Ok(path) => path,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => None,
        };
        self.pending = None;
        Some((purpose, answer))
    }
}
