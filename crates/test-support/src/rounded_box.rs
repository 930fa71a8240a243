//! The patch layout of a rounded box against the generator's ground truth
//! (`mesh_core::generate::rounded_box_labels`): its 6 faces, 12 fillets and 8 corner octants
//! are the layout's face, fillet and node patches (thesis chapter 4).

use mesh_core::generate::BoxPatchKind;
use patchlayout::PatchKind;

/// Whether the layout kind `kind` is the generator's ground-truth kind `truth`: face ↔ face,
/// fillet ↔ fillet, node ↔ corner octant.
pub fn kind_matches(kind: PatchKind, truth: BoxPatchKind) -> bool {
    matches!(
        (kind, truth),
        (PatchKind::Face, BoxPatchKind::Face)
            | (PatchKind::Fillet, BoxPatchKind::Fillet)
            | (PatchKind::Node, BoxPatchKind::Corner)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_layout_kind_matches_exactly_one_truth_kind() {
        let kinds = [PatchKind::Face, PatchKind::Fillet, PatchKind::Node];
        let truth = [BoxPatchKind::Face, BoxPatchKind::Fillet, BoxPatchKind::Corner];
        for (i, &k) in kinds.iter().enumerate() {
            for (j, &t) in truth.iter().enumerate() {
                assert_eq!(kind_matches(k, t), i == j, "{k:?} {t:?}");
            }
        }
    }
}
