//! Every task names each of its genes once and measures only real metrics.

use hoap_tasks::{KickOptions, Metrics, SitOptions, TaskKind, TaskOptions, TaskSpec, ZdtOptions};

#[test]
fn every_task_names_its_genes_and_metrics() {
    let (kick, sit, zdt) = (
        KickOptions::default(),
        SitOptions::default(),
        ZdtOptions::default(),
    );
    let options = TaskOptions {
        kick: &kick,
        sit: &sit,
        zdt: &zdt,
    };
    for kind in TaskKind::ALL {
        let d = TaskSpec::build(kind, options).unwrap().describe();
        assert_eq!(d.gene_names.len(), d.gene_count, "{}", d.name);
        let mut unique = d.gene_names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(
            unique.len(),
            d.gene_count,
            "{}: a gene name repeats",
            d.name
        );
        for m in &d.metrics {
            assert!(Metrics::NAMES.contains(&m.as_str()), "{}: {m}", d.name);
        }
        let robot = matches!(kind, TaskKind::Kick | TaskKind::Sit | TaskKind::Dance);
        assert_eq!(!d.metrics.is_empty(), robot, "{}", d.name);
    }
    let kick = TaskSpec::build(TaskKind::Kick, options).unwrap().describe();
    assert_eq!(kick.gene_names[0], "k1.duration");
    assert_eq!(kick.gene_names[13], "k2.ankle_x");
    assert_eq!(kick.gene_names[40], "k6.duration");
    assert!(!kick.metrics.contains(&"waist_box_distance_m".to_string()));
}
