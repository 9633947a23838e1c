//! Hit-testing: which widget, and which part of it, lies under the pointer.

use super::coverage::Prepared;
use super::domain::Domain2d;
use super::handles::{HandleId, HitTarget};
use super::widget::Tf2d;

/// The result of [`Tf2d::hit_test`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Hit {
    /// Index into [`Tf2d::widgets`].
    pub widget: usize,
    /// What was hit.
    pub target: HitTarget,
}

impl Tf2d {
    /// What lies under `p` (data coordinates). Handles take precedence over bodies: first the
    /// handles within `tolerance_normalized` of `p` (measured in the normalized plane, so the
    /// same on-screen radius on both axes) are searched from the topmost (last) widget down,
    /// and the nearest handle of the first widget that has one wins (the earlier handle on a
    /// tie); then the bodies, topmost first, where `p` is inside or on the hard boundary.
    pub fn hit_test(
        &self,
        p: [f64; 2],
        domain: &Domain2d,
        tolerance_normalized: f64,
    ) -> Option<Hit> {
        for (index, widget) in self.widgets.iter().enumerate().rev() {
            let mut best: Option<(f64, HandleId)> = None;
            for handle in widget.handles(domain) {
                let distance = domain.normalized_distance(p, handle.pos);
                if distance <= tolerance_normalized && best.is_none_or(|(d, _)| distance < d) {
                    best = Some((distance, handle.id));
                }
            }
            if let Some((_, id)) = best {
                return Some(Hit {
                    widget: index,
                    target: HitTarget::Handle(id),
                });
            }
        }
        self.widgets
            .iter()
            .enumerate()
            .rev()
            .find(|(_, w)| Prepared::new(&w.shape, domain, false).contains(p))
            .map(|(widget, _)| Hit {
                widget,
                target: HitTarget::Body,
            })
    }
}
