//! The kinematic pre-check of a group: the robots' collision boxes at their
//! planned poses, frame by frame on the group's clock, each robot carried
//! into the world by its place, tested pair by pair for overlap. Planned
//! bodies that overlap would collide on any robot; the motion is
//! infeasible (`RobotsCollide`) before anything is simulated.

use hoap_models::{Robot, boxes_overlap};
use hoap_pipeline::Trajectory;
use hoap_sim::Placement;
use nalgebra::{Isometry3, Point3, Vector3};

/// Two robots whose planned bodies overlap.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    /// The robots, lower index first.
    pub robots: [usize; 2],
    /// The first frame's time on the group's clock [s].
    pub at_s: f64,
    /// The depth of the overlap along the axis that separates the two
    /// boxes least [m].
    pub depth_m: f64,
    /// The links whose boxes meet, as named in the URDF.
    pub links: [String; 2],
}

/// One collision box in the world, with its bounding sphere.
struct WorldBox {
    pose: Isometry3<f64>,
    half: Vector3<f64>,
    radius: f64,
    link: usize,
}

/// The first frame at which two robots' planned bodies overlap, if any.
/// `plans[k]` is robot k's trajectory in its own frame on the group's clock
/// (its frames at the same period; a robot whose plan has ended holds its
/// last frame), `placements[k]` its place.
pub fn first_collision(
    robot: &Robot,
    placements: &[Placement],
    plans: &[Trajectory],
) -> Option<Collision> {
    if plans.len() < 2 {
        return None;
    }
    let longest = plans.iter().map(|p| p.frames.len()).max().unwrap_or(0);
    let mut boxes: Vec<Vec<WorldBox>> = (0..plans.len()).map(|_| Vec::new()).collect();
    let mut poses = hoap_models::LinkPoses::new();
    for i in 0..longest {
        for (k, plan) in plans.iter().enumerate() {
            let Some(frame) = plan.frames.get(i.min(plan.frames.len().saturating_sub(1))) else {
                continue;
            };
            let place = placements[k].isometry();
            robot.forward_kinematics_into(&(place * frame.waist), &frame.q, &mut poses);
            boxes[k].clear();
            for (link, pose) in poses.iter().enumerate() {
                for b in &robot.links[link].collision {
                    boxes[k].push(WorldBox {
                        pose: pose * b.origin,
                        half: b.half_extents,
                        radius: b.half_extents.norm(),
                        link,
                    });
                }
            }
        }
        let time_s = i as f64 * plans[0].dt;
        for a in 0..plans.len() {
            for b in a + 1..plans.len() {
                if let Some((depth_m, la, lb)) = overlap(&boxes[a], &boxes[b]) {
                    return Some(Collision {
                        robots: [a, b],
                        at_s: time_s,
                        depth_m,
                        links: [robot.links[la].name.clone(), robot.links[lb].name.clone()],
                    });
                }
            }
        }
    }
    None
}

/// The deepest overlap of a box of `a` with a box of `b`, with their links.
fn overlap(a: &[WorldBox], b: &[WorldBox]) -> Option<(f64, usize, usize)> {
    let (ca, ra) = bounds(a);
    let (cb, rb) = bounds(b);
    if (ca - cb).norm() > ra + rb {
        return None;
    }
    let mut deepest: Option<(f64, usize, usize)> = None;
    for x in a {
        let px = Point3::from(x.pose.translation.vector);
        for y in b {
            let py = Point3::from(y.pose.translation.vector);
            if (px - py).norm() > x.radius + y.radius {
                continue;
            }
            if let Some(d) = boxes_overlap(&x.pose, &x.half, &y.pose, &y.half)
                && deepest.is_none_or(|(best, _, _)| d > best)
            {
                deepest = Some((d, x.link, y.link));
            }
        }
    }
    deepest
}

/// A sphere around every box of a robot: the centroid of the box centres and
/// the largest reach from it.
fn bounds(boxes: &[WorldBox]) -> (Point3<f64>, f64) {
    let n = boxes.len().max(1) as f64;
    let centre = boxes
        .iter()
        .fold(Vector3::zeros(), |s, b| s + b.pose.translation.vector)
        / n;
    let centre = Point3::from(centre);
    let radius = boxes
        .iter()
        .map(|b| (Point3::from(b.pose.translation.vector) - centre).norm() + b.radius)
        .fold(0.0, f64::max);
    (centre, radius)
}
