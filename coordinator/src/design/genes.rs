//! The genotype of the interactive GA: the 18 real values of the paper's
//! Table 2, each in [0, 1], mapped linearly onto the pose parameter's gene
//! range (`hoap_pipeline::RANGES[..].gene`, the deliberately narrow range).
//! The support type (a) and the landing point (b) are not genes: the user
//! chooses them (§3.6: "deciding the landing position by IEC prevents the
//! convergence of the other parameters").

use hoap_pipeline::{GENE_COUNT, Landing, Pose, RANGES, SupportType};

/// Genes of one candidate pose (Table 2: 3 + 3 + 8 + 1 + 3).
pub(crate) const IEC_GENES: usize = 18;

/// Index in `RANGES` of the first IEC gene (swing.r_m): RANGES holds the
/// landing (3 parameters) first, then exactly the 18 parameters of Table 2.
const FIRST: usize = 3;

const _: () = assert!(FIRST + IEC_GENES == GENE_COUNT - 1);

/// The pose of a candidate: `support` and `landing` as the user chose them,
/// the rest from the 18 genes (clamped to [0, 1]).
pub(crate) fn pose_of(support: SupportType, landing: Landing, genes: &[f64]) -> Pose {
    debug_assert_eq!(genes.len(), IEC_GENES);
    let mut v = [0.0; GENE_COUNT - 1];
    v[0] = landing.r_m;
    v[1] = landing.theta_rad;
    v[2] = landing.phi_rad;
    for (k, g) in genes.iter().enumerate() {
        let r = &RANGES[FIRST + k].gene;
        v[FIRST + k] = r.0 + g.clamp(0.0, 1.0) * (r.1 - r.0);
    }
    Pose::from_params(support, &v)
}

/// The names of the 18 genes, as in motion files (`swing.r_m`, ...).
pub(crate) fn names() -> Vec<&'static str> {
    RANGES[FIRST..].iter().map(|r| r.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_genes_are_table_2() {
        let n = names();
        assert_eq!(n.len(), 18);
        assert_eq!(n[0], "swing.r_m");
        assert_eq!(n[5], "swing.yaw_rad");
        assert!(n[6..14].iter().all(|s| s.starts_with("arms.")));
        assert_eq!(n[14], "waist.height_m");
        assert_eq!(
            &n[15..],
            ["waist.roll_rad", "waist.pitch_rad", "waist.yaw_rad"]
        );
    }

    #[test]
    fn genes_map_onto_the_gene_ranges_and_keep_the_landing() {
        let landing = Landing {
            r_m: 0.02,
            theta_rad: 0.3,
            phi_rad: -0.1,
        };
        let p = pose_of(SupportType::Left, landing, &[1.0; IEC_GENES]);
        assert_eq!(p.support, SupportType::Left);
        assert_eq!(p.landing, landing);
        let v = p.params();
        for k in 0..IEC_GENES {
            let want = RANGES[FIRST + k].gene.1;
            assert!(
                (v[FIRST + k] - want).abs() < 1e-12,
                "{}",
                RANGES[FIRST + k].name
            );
        }
        let p = pose_of(SupportType::Both, landing, &[0.0; IEC_GENES]);
        assert_eq!(p.waist.height_m, RANGES[FIRST + 14].gene.0);
        assert!(p.first_invalid().is_none());
    }
}
