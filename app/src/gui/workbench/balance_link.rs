//! "Balance" in the 1D editor linked to the main view: each feature's share of the view's
//! visibility histogram for the editor to show, a balance the editor asked for started in the
//! background (`balance_job.rs`), and a finished one applied as one undo step.

use super::Workbench;
use super::balance_job::{Balancing, Request, feature_shares, percents};

impl Workbench {
    /// Hands the 1D editor its feature shares: those of the last visibility histogram while it
    /// was measured for the document as it is (none from an older one: a histogram the viewport
    /// measured before an edit is stale until the next arrives).
    pub(super) fn link_balance(&mut self) {
        let generation = self.doc.generation();
        let overlay = &mut self.editors.tf1d.overlay;
        let Some(v) = overlay
            .visibility
            .as_ref()
            .filter(|_| overlay.show_visibility)
        else {
            overlay.shares = Vec::new();
            return;
        };
        // Computed once per histogram, for the document as it was when the histogram came.
        let known = self.shares_seen.as_ref().filter(|(_, seen, _)| seen == v);
        overlay.shares = match known {
            Some((at, _, shares)) if *at == generation => shares.clone(),
            Some(_) => Vec::new(),
            None => {
                let shares = feature_shares(self.doc.preset(), v);
                self.shares_seen = Some((generation, v.clone(), shares.clone()));
                shares
            }
        };
    }

    /// Starts a balance the 1D editor asked for and applies a finished one (every frame,
    /// whether the viewport pane shows or not).
    pub(super) fn poll_balance(&mut self, ctx: &egui::Context) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        if std::mem::take(&mut self.editors.tf1d.balance.requested) && self.balancing.is_none() {
            let (technique, size) = self.main_view();
            let request = Request {
                gpu: self.job_gpu(),
                scene: loaded.scene.clone(),
                preset: self.doc.preset().clone(),
                camera: self.viewport.camera,
                size,
                technique,
                ranges: loaded.field_ranges(),
                range: loaded.histogram_2d.value_range,
                weights: self.editors.tf1d.balance.weights.clone(),
            };
            let ui = &mut self.editors.tf1d.balance;
            match Balancing::spawn(request, self.doc.generation(), ctx) {
                Ok(balancing) => {
                    ui.status = Some("balancing...".to_owned());
                    ui.detail = None;
                    self.balancing = Some(balancing);
                }
                Err(e) => {
                    ui.status = Some("balance failed".to_owned());
                    ui.detail = Some(format!("{e:#}"));
                }
            }
        }
        let Some(balancing) = &self.balancing else {
            self.editors.tf1d.balance.cancel_requested = false;
            return;
        };
        if std::mem::take(&mut self.editors.tf1d.balance.cancel_requested) {
            balancing.cancel();
        }
        let ui = &mut self.editors.tf1d.balance;
        ui.running = true;
        let Some(result) = balancing.poll() else {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
            return;
        };
        let generation = balancing.generation;
        self.balancing = None;
        ui.running = false;
        let (status, detail) = match result {
            Ok(_) if self.doc.generation() != generation => (
                "discarded".to_owned(),
                "The preset changed while balancing: the balance was not applied".to_owned(),
            ),
            Ok(b) => {
                let detail = format!(
                    "Balanced in {} rounds: shares {} before, {} after",
                    b.rounds,
                    percents(&b.before),
                    percents(&b.after)
                );
                self.doc.edit("balance feature opacity", |p| p.tf1d = b.tf);
                (format!("balanced in {} rounds", b.rounds), detail)
            }
            Err(e) if format!("{e:#}") == "cancelled" => (
                "cancelled".to_owned(),
                "The balance was cancelled; the preset is as it was".to_owned(),
            ),
            Err(e) => ("balance failed".to_owned(), format!("{e:#}")),
        };
        ui.status = Some(status);
        ui.detail = Some(detail);
    }
}
