//! The preset library pane: the built-in presets and the user's own (native preset files in
//! the config folder's `library/`), each as a thumbnail rendered headless on the current volume
//! in the background (progressively; the batch is dropped, and so cancelled, when the volume
//! changes). Click a thumbnail to apply it (one undo step); save the current preset; rename and
//! delete the user's presets.

mod card;
pub mod thumbnails;

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::sync::Arc;

use voltf_core::Volume;
use voltf_core::histogram::Histogram1d;
use voltf_core::preset::Preset;
use voltf_core::preset::library::{BuiltIn, Modality, UserLibrary, UserPreset, builtin};
use voltf_render::{Image, JobGpu, OrbitCamera, SceneVolume};

use super::document::Document;
use thumbnails::{Batch, Thumbnails};

/// How the CT presets' Hounsfield units map to the volume's values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CtValues {
    /// Hounsfield units when the volume holds values below −500, else HU + 1000.
    #[default]
    Auto,
    /// The volume holds Hounsfield units.
    Hounsfield,
    /// The volume holds HU + 1000 (unsigned storage, air near 0).
    Unsigned,
}

impl CtValues {
    const ALL: [Self; 3] = [Self::Auto, Self::Hounsfield, Self::Unsigned];

    fn label(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Hounsfield => "Hounsfield units",
            Self::Unsigned => "HU + 1000",
        }
    }

    /// The shift from HU to the volume's values.
    pub fn offset(self, histogram: &Histogram1d) -> f64 {
        match self {
            Self::Auto => builtin::ct_offset(histogram),
            Self::Hounsfield => 0.0,
            Self::Unsigned => builtin::UNSIGNED_CT_OFFSET,
        }
    }
}

/// What the library shows its thumbnails on.
pub struct LibraryInputs<'a> {
    /// The volume.
    pub volume: &'a Arc<Volume>,
    /// Its value histogram (the CT offset, the MR range).
    pub histogram_1d: &'a Histogram1d,
    /// The extents of the 2D TF's axes (the 2D histograms').
    pub ranges: voltf_render::FieldRanges,
    /// The camera the thumbnails are rendered from.
    pub camera: OrbitCamera,
    /// What the thumbnails draw (the volume, or a large image's bricks).
    pub scene: &'a SceneVolume,
    /// The device they render on.
    pub gpu: JobGpu,
    /// A multi-channel image's channels (empty for one channel).
    pub channels: Vec<Arc<Volume>>,
}

/// One preset the library shows.
#[derive(Clone, Debug)]
enum Entry {
    BuiltIn(BuiltIn),
    User(UserPreset),
}

impl Entry {
    fn key(&self) -> String {
        match self {
            Self::BuiltIn(b) => format!("builtin:{}", b.preset.name),
            Self::User(u) => format!("user:{}", u.path.display()),
        }
    }

    fn name(&self) -> &str {
        match self {
            Self::BuiltIn(b) => &b.preset.name,
            Self::User(u) => &u.preset.name,
        }
    }

    fn preset(&self, histogram: &Histogram1d, ct: CtValues) -> Preset {
        match self {
            Self::BuiltIn(b) => b.for_volume(histogram, ct.offset(histogram)),
            Self::User(u) => u.preset.clone(),
        }
    }
}

/// The library pane's state.
pub struct Library {
    user: Option<UserLibrary>,
    builtins: Vec<BuiltIn>,
    users: Vec<UserPreset>,
    errors: Vec<String>,
    /// How CT presets map onto the volume.
    pub ct_values: CtValues,
    /// The name the current preset is saved under.
    pub save_name: String,
    thumbnails: HashMap<String, (egui::TextureHandle, Image)>,
    failed: HashMap<String, String>,
    volume_key: Option<usize>,
    batch: Option<Thumbnails>,
    in_flight: HashSet<String>,
    /// The preset being renamed, the name typed so far, and whether the field has had focus.
    renaming: Option<(PathBuf, String, bool)>,
    confirm_delete: Option<PathBuf>,
}

impl Default for Library {
    fn default() -> Self {
        Self {
            user: None,
            builtins: builtin::all(),
            users: Vec::new(),
            errors: Vec::new(),
            ct_values: CtValues::Auto,
            save_name: String::new(),
            thumbnails: HashMap::new(),
            failed: HashMap::new(),
            volume_key: None,
            batch: None,
            in_flight: HashSet::new(),
            renaming: None,
            confirm_delete: None,
        }
    }
}

impl Library {
    /// Uses `dir` for the user's presets and lists them.
    pub fn set_user_dir(&mut self, dir: PathBuf) {
        self.user = Some(UserLibrary::new(dir));
        self.reload();
    }

    /// The built-in presets' names, in display order.
    pub fn builtin_names(&self) -> Vec<String> {
        self.builtins
            .iter()
            .map(|b| b.preset.name.clone())
            .collect()
    }

    /// The user's presets.
    pub fn user_presets(&self) -> &[UserPreset] {
        &self.users
    }

    /// How many thumbnails are ready.
    pub fn thumbnail_count(&self) -> usize {
        self.thumbnails.len()
    }

    /// The thumbnail of the preset called `name` (built-in ones first), once rendered.
    pub fn thumbnail(&self, name: &str) -> Option<&Image> {
        let entry = self.entries().into_iter().find(|e| e.name() == name)?;
        self.thumbnails.get(&entry.key()).map(|(_, image)| image)
    }

    /// The preset called `name` (built-in ones first) as it applies to a volume with
    /// `histogram`.
    pub fn preset_for(&self, name: &str, histogram: &Histogram1d) -> Option<Preset> {
        let entry = self.entries().into_iter().find(|e| e.name() == name)?;
        Some(entry.preset(histogram, self.ct_values))
    }

    /// Whether a batch of thumbnails is rendering.
    pub fn is_rendering(&self) -> bool {
        self.batch.is_some()
    }

    /// Re-reads the user's folder.
    pub fn reload(&mut self) {
        let Some(user) = &self.user else { return };
        let (users, errors) = user.list();
        self.users = users;
        self.errors = errors.iter().map(ToString::to_string).collect();
        let live: HashSet<String> = self.entries().iter().map(Entry::key).collect();
        self.thumbnails.retain(|k, _| live.contains(k));
        self.failed.retain(|k, _| live.contains(k));
    }

    /// Saves `preset` to the user's library under `name`.
    pub fn save(&mut self, preset: &Preset, name: &str) -> anyhow::Result<PathBuf> {
        let Some(user) = &self.user else {
            anyhow::bail!("no config folder for the library (set VOLTF_CONFIG_DIR or HOME)");
        };
        let named = Preset {
            name: name.to_owned(),
            ..preset.clone()
        };
        let saved = user.save(&named)?;
        self.reload();
        Ok(saved.path)
    }

    fn entries(&self) -> Vec<Entry> {
        let builtins = self.builtins.iter().cloned().map(Entry::BuiltIn);
        builtins
            .chain(self.users.iter().cloned().map(Entry::User))
            .collect()
    }

    /// Forgets every thumbnail (they are rendered again).
    pub fn refresh(&mut self) {
        self.batch = None;
        self.in_flight.clear();
        self.thumbnails.clear();
        self.failed.clear();
    }

    /// Draws the pane: applying a preset edits `doc`; returns a message for the status line.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        inputs: &LibraryInputs<'_>,
    ) -> Option<String> {
        let mut message = None;
        self.poll(ui.ctx(), inputs);
        ui.horizontal_wrapped(|ui| {
            ui.label("Save as");
            if self.save_name.is_empty() {
                self.save_name.clone_from(&doc.preset().name);
            }
            ui.add(egui::TextEdit::singleline(&mut self.save_name).desired_width(140.0))
                .on_hover_text("The name the current preset is saved under");
            let can_save = self.user.is_some() && !self.save_name.trim().is_empty();
            if ui
                .add_enabled(can_save, egui::Button::new("Save to library"))
                .on_hover_text("Store the current preset (native JSON) in your library")
                .on_disabled_hover_text("Needs a name and a config folder")
                .clicked()
            {
                let name = self.save_name.trim().to_owned();
                message = Some(match self.save(doc.preset(), &name) {
                    Ok(path) => format!("saved {name:?} to {}", path.display()),
                    Err(e) => format!("library: {e:#}"),
                });
            }
        });
        ui.horizontal_wrapped(|ui| {
            let before = self.ct_values;
            egui::ComboBox::from_label("CT values")
                .selected_text(self.ct_values.label())
                .show_ui(ui, |ui| {
                    for v in CtValues::ALL {
                        ui.selectable_value(&mut self.ct_values, v, v.label());
                    }
                })
                .response
                .on_hover_text(format!(
                    "The CT presets are in Hounsfield units; auto shifts them by {} when the \
                     volume has no value below −500 (unsigned CT storage)",
                    builtin::UNSIGNED_CT_OFFSET
                ));
            if before != self.ct_values {
                self.refresh();
            }
            if ui
                .button("Refresh")
                .on_hover_text("Render every thumbnail again (from the viewport's camera)")
                .clicked()
            {
                self.refresh();
            }
            let total = self.builtins.len() + self.users.len();
            if self.batch.is_some() {
                ui.spinner();
                ui.label(format!("{} of {total} thumbnails", self.thumbnails.len()));
            }
        });
        ui.separator();
        egui::ScrollArea::vertical()
            .id_salt("library")
            .auto_shrink([false, false])
            .show(ui, |ui| {
                if let Some(m) = self.cards_ui(ui, doc, inputs) {
                    message = Some(m);
                }
            });
        message
    }

    fn cards_ui(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Document,
        inputs: &LibraryInputs<'_>,
    ) -> Option<String> {
        let mut message = None;
        // Rows of as many cards as fit (nested layouts do not wrap in egui).
        let card_width = thumbnails::THUMBNAIL_PX as f32 + ui.spacing().item_spacing.x;
        let columns = ((ui.available_width() / card_width).floor() as usize).max(1);
        match &self.user {
            Some(user) => ui.strong(format!("Yours ({})", user.dir().display())),
            None => ui.strong("Yours (no config folder)"),
        };
        if self.users.is_empty() {
            ui.label("Nothing saved yet: “Save to library” stores the current preset here.");
        }
        for row in self.users.clone().chunks(columns) {
            ui.horizontal_top(|ui| {
                for u in row {
                    let entry = Entry::User(u.clone());
                    ui.vertical(|ui| {
                        ui.set_width(thumbnails::THUMBNAIL_PX as f32);
                        if self.card_ui(ui, &entry, "yours").clicked() {
                            message = Some(self.apply(doc, &entry, inputs.histogram_1d));
                        }
                        if let Some(m) = self.manage_ui(ui, u) {
                            message = Some(m);
                        }
                    });
                }
            });
        }
        ui.add_space(6.0);
        ui.strong("Built-in");
        for row in self.builtins.clone().chunks(columns) {
            ui.horizontal(|ui| {
                for b in row {
                    let hint = if b.modality == Modality::Ct {
                        "CT, Hounsfield units"
                    } else {
                        "MR, over the central 99 % of the values"
                    };
                    let entry = Entry::BuiltIn(b.clone());
                    if self.card_ui(ui, &entry, hint).clicked() {
                        message = Some(self.apply(doc, &entry, inputs.histogram_1d));
                    }
                }
            });
        }
        for e in &self.errors {
            ui.colored_label(ui.visuals().warn_fg_color, e);
        }
        message
    }

    fn apply(&mut self, doc: &mut Document, entry: &Entry, histogram: &Histogram1d) -> String {
        let preset = entry.preset(histogram, self.ct_values);
        let name = entry.name().to_owned();
        doc.edit(&format!("apply library preset {name:?}"), |p| *p = preset);
        format!("applied {name:?}")
    }

    fn card_ui(&mut self, ui: &mut egui::Ui, entry: &Entry, hint: &str) -> egui::Response {
        let key = entry.key();
        card::card_ui(
            ui,
            entry.name(),
            hint,
            self.thumbnails.get(&key).map(|(t, _)| t),
            self.failed.get(&key).map(String::as_str),
        )
    }

    /// Rename and delete under a user preset's card.
    fn manage_ui(&mut self, ui: &mut egui::Ui, entry: &UserPreset) -> Option<String> {
        let user = self.user.clone()?;
        if let Some((path, name, focused)) = &mut self.renaming
            && *path == entry.path
        {
            let label = ui.label("new name");
            let chars = name.chars().count();
            let mut output = egui::TextEdit::singleline(name)
                .desired_width(thumbnails::THUMBNAIL_PX as f32)
                .show(ui);
            let field = output.response.response.clone().labelled_by(label.id);
            if !*focused {
                // Start with the whole old name selected: typing replaces it.
                field.request_focus();
                let all = egui::text::CCursorRange::two(
                    egui::text::CCursor::new(0),
                    egui::text::CCursor::new(chars),
                );
                output.state.cursor.set_char_range(Some(all));
                output.state.store(ui.ctx(), field.id);
                *focused = true;
            }
            let (ok, cancel_clicked) = ui
                .horizontal(|ui| {
                    (
                        ui.small_button("OK").clicked(),
                        ui.small_button("Cancel").clicked(),
                    )
                })
                .inner;
            let done = ok || (field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)));
            let cancel = cancel_clicked || ui.input(|i| i.key_pressed(egui::Key::Escape));
            if cancel {
                self.renaming = None;
            } else if done {
                let name = name.trim().to_owned();
                self.renaming = None;
                if name.is_empty() {
                    return None;
                }
                let result = user.rename(entry, &name);
                self.reload();
                return Some(match result {
                    Ok(_) => format!("renamed to {name:?}"),
                    Err(e) => format!("library: {e}"),
                });
            }
            return None;
        }
        let mut message = None;
        ui.horizontal(|ui| {
            if self.confirm_delete.as_ref() == Some(&entry.path) {
                if ui
                    .small_button("Really delete")
                    .on_hover_text(format!("Delete {}", entry.path.display()))
                    .clicked()
                {
                    self.confirm_delete = None;
                    let result = user.delete(entry);
                    self.reload();
                    message = Some(match result {
                        Ok(()) => format!("deleted {:?} from the library", entry.preset.name),
                        Err(e) => format!("library: {e}"),
                    });
                }
                if ui.small_button("Keep").clicked() {
                    self.confirm_delete = None;
                }
            } else {
                if ui
                    .small_button("Rename")
                    .on_hover_text("Type the new name, then Enter")
                    .clicked()
                {
                    self.renaming = Some((entry.path.clone(), entry.preset.name.clone(), false));
                }
                if ui
                    .small_button("Delete")
                    .on_hover_text("Remove this preset from your library (asks first)")
                    .clicked()
                {
                    self.confirm_delete = Some(entry.path.clone());
                }
            }
        });
        message
    }

    /// Takes finished thumbnails, drops them all when the volume changed, and starts a batch
    /// for the entries that have none.
    fn poll(&mut self, ctx: &egui::Context, inputs: &LibraryInputs<'_>) {
        let volume_key = Arc::as_ptr(inputs.volume) as usize;
        if self.volume_key != Some(volume_key) {
            self.refresh();
            self.volume_key = Some(volume_key);
        }
        if let Some(batch) = &self.batch {
            if let Some(done) = batch.poll() {
                for (key, result) in done {
                    self.in_flight.remove(&key);
                    match result {
                        Ok(image) => {
                            let size = [image.size[0] as usize, image.size[1] as usize];
                            let color =
                                egui::ColorImage::from_rgba_unmultiplied(size, &image.rgba8);
                            let texture = ctx.load_texture(
                                format!("library {key}"),
                                color,
                                egui::TextureOptions::LINEAR,
                            );
                            self.thumbnails.insert(key, (texture, image));
                        }
                        Err(e) => {
                            self.failed.insert(key, format!("{e:#}"));
                        }
                    }
                }
            } else {
                self.batch = None;
                self.in_flight.clear();
            }
        }
        // Every entry has its thumbnail (or failed): nothing to start, nothing to clone.
        let settled = self.thumbnails.len() + self.failed.len();
        if self.batch.is_some() || settled >= self.builtins.len() + self.users.len() {
            return;
        }
        let missing: Vec<(String, Preset)> = self
            .entries()
            .iter()
            .filter(|e| {
                let k = e.key();
                !self.thumbnails.contains_key(&k) && !self.failed.contains_key(&k)
            })
            .map(|e| (e.key(), e.preset(inputs.histogram_1d, self.ct_values)))
            .collect();
        if missing.is_empty() {
            return;
        }
        self.in_flight = missing.iter().map(|(k, _)| k.clone()).collect();
        let batch = Batch {
            presets: missing,
            scene: inputs.scene.clone(),
            ranges: inputs.ranges.clone(),
            camera: inputs.camera,
            channels: inputs.channels.clone(),
        };
        match Thumbnails::spawn(batch, inputs.gpu.clone(), ctx) {
            Ok(t) => self.batch = Some(t),
            Err(e) => self.errors.push(format!("thumbnails: {e:#}")),
        }
    }
}
