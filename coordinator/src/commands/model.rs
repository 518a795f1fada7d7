//! `hoap-evo model`: the robot model's summary (joints in order with limits,
//! link masses, total mass, the standing pose's waist height and centre of
//! mass), as text or as a JSON object.

use hoap_models::{HOAP1_SOURCE, HOAP1_URDF, Robot};
use serde::Serialize;

use super::{Context, print_json};
use crate::cli::ModelArgs;
use crate::error::{Failure, ResultExt};

/// The JSON shape of the summary.
#[derive(Debug, Serialize)]
pub(crate) struct ModelSummary {
    pub source: String,
    pub name: String,
    pub joints: Vec<JointSummary>,
    pub links: Vec<LinkSummary>,
    pub total_mass_kg: f64,
    pub standing: StandingSummary,
}

#[derive(Debug, Serialize)]
pub(crate) struct JointSummary {
    pub index: usize,
    pub name: String,
    /// rad.
    pub lower: f64,
    /// rad.
    pub upper: f64,
    /// N m.
    pub effort: f64,
    /// rad/s.
    pub velocity: f64,
}

#[derive(Debug, Serialize)]
pub(crate) struct LinkSummary {
    pub name: String,
    pub mass: f64,
}

#[derive(Debug, Serialize)]
pub(crate) struct StandingSummary {
    pub waist_height_m: f64,
    pub com_m: [f64; 3],
}

impl ModelSummary {
    pub(crate) fn of(robot: &Robot) -> ModelSummary {
        let stand = robot.standing_pose();
        let poses = robot.forward_kinematics(&stand.waist, &stand.q);
        let com = robot.center_of_mass(&poses);
        ModelSummary {
            source: robot.source.clone(),
            name: robot.name.clone(),
            joints: robot
                .joints
                .iter()
                .enumerate()
                .map(|(index, j)| JointSummary {
                    index,
                    name: j.name.clone(),
                    lower: j.lower,
                    upper: j.upper,
                    effort: j.effort,
                    velocity: j.velocity,
                })
                .collect(),
            links: robot
                .links
                .iter()
                .map(|l| LinkSummary {
                    name: l.name.clone(),
                    mass: l.mass,
                })
                .collect(),
            total_mass_kg: robot.total_mass(),
            standing: StandingSummary {
                waist_height_m: stand.waist.translation.z,
                com_m: [com.x, com.y, com.z],
            },
        }
    }

    fn print_text(&self) {
        println!("model {} ({})", self.name, self.source);
        println!();
        println!(
            "{:>3}  {:<18} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7}",
            "#", "joint", "lower", "upper", "lower", "upper", "effort", "vel"
        );
        println!(
            "{:>3}  {:<18} {:>9} {:>9} {:>8} {:>8} {:>7} {:>7}",
            "", "", "[rad]", "[rad]", "[deg]", "[deg]", "[N m]", "[rad/s]"
        );
        for j in &self.joints {
            println!(
                "{:>3}  {:<18} {:>9.4} {:>9.4} {:>8.1} {:>8.1} {:>7.2} {:>7.2}",
                j.index,
                j.name,
                j.lower,
                j.upper,
                j.lower.to_degrees(),
                j.upper.to_degrees(),
                j.effort,
                j.velocity
            );
        }
        println!();
        println!("{:<22} {:>9}", "link", "mass [kg]");
        for l in &self.links {
            println!("{:<22} {:>9.4}", l.name, l.mass);
        }
        println!("{:<22} {:>9.4}", "total", self.total_mass_kg);
        println!();
        let [x, y, z] = self.standing.com_m;
        println!(
            "standing (all joints 0, soles on z = 0): waist height {:.4} m, centre of mass ({x:.4}, {y:.4}, {z:.4}) m",
            self.standing.waist_height_m
        );
    }
}

pub(crate) fn run(args: &ModelArgs, ctx: Context) -> Result<(), Failure> {
    let robot = match &args.urdf {
        Some(path) => Robot::from_urdf_file(path).input()?,
        None => Robot::from_urdf_str(HOAP1_URDF, HOAP1_SOURCE).internal()?,
    };
    let summary = ModelSummary::of(&robot);
    if ctx.json {
        print_json(&summary)
    } else {
        summary.print_text();
        Ok(())
    }
}
