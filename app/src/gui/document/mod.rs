//! The edited preset with an undo history of named steps.
//!
//! Every change goes through [`Document::edit`] (or [`Document::replace`]), which records the
//! state before it, so undo and redo give back exactly the previous [`Preset`] (compared with
//! `==`). A drag is one step: while a gesture is open ([`Document::begin_gesture`]), consecutive
//! edits with the same description merge into the step the first of them made. The history is
//! bounded ([`MAX_HISTORY`] steps); the oldest steps fall off first.

use voltf_core::preset::Preset;

/// How many undo steps the document keeps; older ones are dropped.
pub const MAX_HISTORY: usize = 200;

/// One named step of the history: the state *before* the step and its description.
#[derive(Clone, Debug)]
struct Step {
    description: String,
    before: Preset,
}

/// The preset being edited, its undo/redo history and whether it differs from the saved file.
#[derive(Clone, Debug)]
pub struct Document {
    preset: Preset,
    /// Steps that undo walks back, oldest first.
    undo: Vec<Step>,
    /// Steps that redo walks forward, the next one last; each holds the state *after* it.
    redo: Vec<Step>,
    generation: u64,
    /// The generation that was saved, `None` when no state since then can be reached again.
    saved_generation: Option<u64>,
    /// The generation of each state reachable by undo, parallel to `undo` (the state before step
    /// k had generation `undo_generations[k]`), so that undoing back to the saved state clears
    /// the dirty flag.
    undo_generations: Vec<u64>,
    redo_generations: Vec<u64>,
    /// A drag or other gesture in progress: edits with this description merge into one step.
    gesture: Option<String>,
    /// Whether the open gesture already made its step.
    gesture_has_step: bool,
    next_generation: u64,
}

impl Document {
    /// A document holding `preset`, with an empty history, not dirty.
    pub fn new(preset: Preset) -> Self {
        Self {
            preset,
            undo: Vec::new(),
            redo: Vec::new(),
            generation: 0,
            saved_generation: Some(0),
            undo_generations: Vec::new(),
            redo_generations: Vec::new(),
            gesture: None,
            gesture_has_step: false,
            next_generation: 1,
        }
    }

    /// The current preset.
    pub fn preset(&self) -> &Preset {
        &self.preset
    }

    /// A number that changes on every edit, undo, redo and replace (never repeats), so that a
    /// viewer can recompute what depends on the preset when it changes.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Changes the preset with `f` as one undo step named `description`. An edit that leaves
    /// the preset equal to what it was records nothing. Inside a gesture
    /// ([`Document::begin_gesture`]) edits with the gesture's description merge into one step.
    pub fn edit(&mut self, description: &str, f: impl FnOnce(&mut Preset)) {
        let mut next = self.preset.clone();
        f(&mut next);
        if next == self.preset {
            return;
        }
        let merging = self.gesture_has_step && self.gesture.as_deref() == Some(description);
        if merging {
            self.preset = next;
        } else {
            let before = std::mem::replace(&mut self.preset, next);
            self.push_undo(description, before);
            if self.gesture.as_deref() == Some(description) {
                self.gesture_has_step = true;
            }
        }
        self.redo.clear();
        self.redo_generations.clear();
        self.bump();
    }

    /// Replaces the whole preset (open, import, reset) as one undo step named `description`.
    pub fn replace(&mut self, description: &str, preset: Preset) {
        self.end_gesture();
        self.edit(description, |p| *p = preset);
    }

    /// Opens a gesture (a drag): until [`Document::end_gesture`], edits named `description`
    /// merge into the one undo step the first of them makes. An edit with another description
    /// makes its own step as usual.
    pub fn begin_gesture(&mut self, description: &str) {
        self.gesture = Some(description.to_owned());
        self.gesture_has_step = false;
    }

    /// Closes the open gesture, if any: the next edit makes a new step.
    pub fn end_gesture(&mut self) {
        self.gesture = None;
        self.gesture_has_step = false;
    }

    /// Whether a gesture is open.
    pub fn in_gesture(&self) -> bool {
        self.gesture.is_some()
    }

    /// [`Document::edit`] as part of a drag: opens a gesture named `description` unless one with
    /// that name is open, so that calling this on every frame of a drag makes one step. Close it
    /// with [`Document::end_gesture`] when the drag stops.
    pub fn edit_merging(&mut self, description: &str, f: impl FnOnce(&mut Preset)) {
        if self.gesture.as_deref() != Some(description) {
            self.begin_gesture(description);
        }
        self.edit(description, f);
    }

    /// Goes back one step; `false` when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        self.end_gesture();
        let (Some(step), Some(generation)) = (self.undo.pop(), self.undo_generations.pop()) else {
            return false;
        };
        let after = std::mem::replace(&mut self.preset, step.before);
        self.redo.push(Step {
            description: step.description,
            before: after,
        });
        self.redo_generations.push(self.generation);
        self.generation = generation;
        true
    }

    /// Goes forward one undone step; `false` when there is nothing to redo.
    pub fn redo(&mut self) -> bool {
        self.end_gesture();
        let (Some(step), Some(generation)) = (self.redo.pop(), self.redo_generations.pop()) else {
            return false;
        };
        let before = std::mem::replace(&mut self.preset, step.before);
        self.undo.push(Step {
            description: step.description,
            before,
        });
        self.undo_generations.push(self.generation);
        self.generation = generation;
        true
    }

    /// Whether there is a step to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is a step to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// The descriptions of the steps undo would walk back, oldest first.
    pub fn undo_descriptions(&self) -> impl DoubleEndedIterator<Item = &str> {
        self.undo.iter().map(|s| s.description.as_str())
    }

    /// The descriptions of the steps redo would walk forward, the next one first.
    pub fn redo_descriptions(&self) -> impl DoubleEndedIterator<Item = &str> {
        self.redo.iter().rev().map(|s| s.description.as_str())
    }

    /// Whether the preset differs from the last saved (or initial) state.
    pub fn is_dirty(&self) -> bool {
        self.saved_generation != Some(self.generation)
    }

    /// Records the current state as saved: [`Document::is_dirty`] is false until the next change.
    pub fn mark_saved(&mut self) {
        self.saved_generation = Some(self.generation);
    }

    fn push_undo(&mut self, description: &str, before: Preset) {
        self.undo.push(Step {
            description: description.to_owned(),
            before,
        });
        self.undo_generations.push(self.generation);
        if self.undo.len() > MAX_HISTORY {
            let excess = self.undo.len() - MAX_HISTORY;
            self.undo.drain(..excess);
            self.undo_generations.drain(..excess);
        }
    }

    /// A fresh generation number for a new state. Undo and redo restore the old numbers of the
    /// states they return to, so the saved state is recognized again.
    fn bump(&mut self) {
        self.generation = self.next_generation;
        self.next_generation += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use voltf_core::tf::OpacityNode;

    fn preset_with(xs: &[f64]) -> Preset {
        let mut p = Preset::default();
        p.tf1d.opacity = xs.iter().map(|&x| OpacityNode::linear(x, 0.5)).collect();
        p
    }

    #[test]
    fn undo_and_redo_return_the_exact_states() {
        let s0 = preset_with(&[0.0, 1.0]);
        let mut doc = Document::new(s0.clone());
        doc.edit("move opacity node 1", |p| p.tf1d.opacity[1].x = 0.8);
        let s1 = doc.preset().clone();
        doc.edit("add opacity node", |p| {
            p.tf1d.opacity.push(OpacityNode::linear(2.0, 0.1));
        });
        let s2 = doc.preset().clone();
        assert_ne!(s0, s1);
        assert_ne!(s1, s2);
        assert!(doc.undo());
        assert_eq!(doc.preset(), &s1);
        assert!(doc.undo());
        assert_eq!(doc.preset(), &s0);
        assert!(!doc.undo(), "nothing left to undo");
        assert_eq!(doc.preset(), &s0);
        assert!(doc.redo());
        assert_eq!(doc.preset(), &s1);
        assert!(doc.redo());
        assert_eq!(doc.preset(), &s2);
        assert!(!doc.redo());
    }

    #[test]
    fn a_new_edit_clears_redo() {
        let mut doc = Document::new(preset_with(&[0.0]));
        doc.edit("a", |p| p.name = "a".into());
        doc.edit("b", |p| p.name = "b".into());
        assert!(doc.undo());
        assert!(doc.can_redo());
        doc.edit("c", |p| p.name = "c".into());
        assert!(!doc.can_redo());
        assert!(!doc.redo());
        assert_eq!(doc.preset().name, "c");
        assert_eq!(doc.undo_descriptions().collect::<Vec<_>>(), ["a", "c"]);
    }

    #[test]
    fn a_gesture_makes_one_step() {
        let s0 = preset_with(&[0.0, 1.0]);
        let mut doc = Document::new(s0.clone());
        for k in 1..=10 {
            doc.edit_merging("move opacity node 1", |p| {
                p.tf1d.opacity[1].x = 1.0 - 0.05 * f64::from(k);
            });
        }
        doc.end_gesture();
        assert_eq!(doc.undo_descriptions().count(), 1);
        assert!((doc.preset().tf1d.opacity[1].x - 0.5).abs() < 1e-12);
        assert!(doc.undo());
        assert_eq!(doc.preset(), &s0);
        // A second drag after the first ended is its own step.
        doc.edit_merging("move opacity node 1", |p| p.tf1d.opacity[1].x = 0.3);
        doc.end_gesture();
        doc.edit_merging("move opacity node 1", |p| p.tf1d.opacity[1].x = 0.2);
        doc.end_gesture();
        assert_eq!(doc.undo_descriptions().count(), 2);
    }

    #[test]
    fn other_edits_inside_a_gesture_are_their_own_steps() {
        let mut doc = Document::new(preset_with(&[0.0, 1.0]));
        doc.begin_gesture("drag");
        doc.edit("drag", |p| p.tf1d.opacity[0].a = 0.1);
        doc.edit("rename", |p| p.name = "x".into());
        doc.edit("drag", |p| p.tf1d.opacity[0].a = 0.2);
        doc.end_gesture();
        assert_eq!(
            doc.undo_descriptions().collect::<Vec<_>>(),
            ["drag", "rename"]
        );
    }

    #[test]
    fn generation_changes_on_every_change_and_not_on_no_ops() {
        let mut doc = Document::new(preset_with(&[0.0]));
        let mut seen = vec![doc.generation()];
        doc.edit("a", |p| p.name = "a".into());
        seen.push(doc.generation());
        doc.edit("same", |p| p.name = "a".into());
        assert_eq!(doc.generation(), seen[1], "an edit that changes nothing");
        assert_eq!(doc.undo_descriptions().count(), 1);
        doc.replace("open preset", preset_with(&[3.0]));
        seen.push(doc.generation());
        assert!(doc.undo());
        seen.push(doc.generation());
        assert!(doc.redo());
        seen.push(doc.generation());
        for pair in seen.windows(2) {
            assert_ne!(pair[0], pair[1]);
        }
    }

    #[test]
    fn dirty_follows_the_saved_state_through_undo_and_redo() {
        let mut doc = Document::new(preset_with(&[0.0]));
        assert!(!doc.is_dirty());
        doc.edit("a", |p| p.name = "a".into());
        assert!(doc.is_dirty());
        doc.mark_saved();
        assert!(!doc.is_dirty());
        doc.edit("b", |p| p.name = "b".into());
        assert!(doc.is_dirty());
        assert!(doc.undo());
        assert!(!doc.is_dirty(), "back at the saved state");
        assert!(doc.undo());
        assert!(doc.is_dirty());
        assert!(doc.redo());
        assert!(!doc.is_dirty());
        // Leaving the saved state through a new branch makes it unreachable: dirty for good.
        assert!(doc.undo());
        doc.edit("c", |p| p.name = "c".into());
        assert!(doc.is_dirty());
        assert!(doc.undo());
        assert!(
            doc.is_dirty(),
            "the saved state was on the abandoned branch"
        );
    }

    #[test]
    fn history_is_bounded() {
        let mut doc = Document::new(Preset::default());
        for k in 0..(MAX_HISTORY + 50) {
            doc.edit(&format!("step {k}"), |p| {
                p.opacity_unit_distance = 1.0 + k as f64;
            });
        }
        assert_eq!(doc.undo_descriptions().count(), MAX_HISTORY);
        let mut undone = 0;
        while doc.undo() {
            undone += 1;
        }
        assert_eq!(undone, MAX_HISTORY);
        // The oldest 50 steps fell off: the state reached is the one after step 49.
        assert!((doc.preset().opacity_unit_distance - 50.0).abs() < 1e-12);
    }
}
