//! CSV files of a trajectory, what a HOAP-1 controller and a plotting tool
//! consume: `joints.csv` (time, then the 20 joints by URDF name, radians),
//! `waist.csv` (time, x, y, z, roll, pitch, yaw of the root link; URDF rpy:
//! R = Rz(yaw) Ry(pitch) Rx(roll)) and `zmp.csv` (time, desired ZMP x y,
//! computed ZMP x y, centre of mass x y z). One row per frame.

use std::io::{self, Write};
use std::path::Path;

use hoap_models::JOINT_NAMES;

use super::trajectory::Trajectory;

/// Writes `joints.csv`.
pub fn write_joints(w: &mut impl Write, t: &Trajectory) -> io::Result<()> {
    write!(w, "time")?;
    for name in JOINT_NAMES {
        write!(w, ",{name}")?;
    }
    writeln!(w)?;
    for f in &t.frames {
        write!(w, "{:.3}", f.time_s)?;
        for q in f.q {
            write!(w, ",{q:.6}")?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Writes `waist.csv`.
pub fn write_waist(w: &mut impl Write, t: &Trajectory) -> io::Result<()> {
    writeln!(w, "time,x,y,z,roll,pitch,yaw")?;
    for f in &t.frames {
        let p = f.waist.translation.vector;
        let (roll, pitch, yaw) = f.waist.rotation.euler_angles();
        writeln!(
            w,
            "{:.3},{:.6},{:.6},{:.6},{roll:.6},{pitch:.6},{yaw:.6}",
            f.time_s, p.x, p.y, p.z
        )?;
    }
    Ok(())
}

/// Writes `zmp.csv`.
pub fn write_zmp(w: &mut impl Write, t: &Trajectory) -> io::Result<()> {
    writeln!(
        w,
        "time,zmp_desired_x,zmp_desired_y,zmp_computed_x,zmp_computed_y,com_x,com_y,com_z"
    )?;
    for f in &t.frames {
        let (d, c, m) = (f.zmp_desired, f.zmp_computed, f.com);
        writeln!(
            w,
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            f.time_s, d[0], d[1], c[0], c[1], m[0], m[1], m[2]
        )?;
    }
    Ok(())
}

/// Writes the three files into `dir` (created if missing).
pub fn write_all(dir: &Path, t: &Trajectory) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    type Writer = fn(&mut io::BufWriter<std::fs::File>, &Trajectory) -> io::Result<()>;
    let files: [(&str, Writer); 3] = [
        ("joints.csv", |w, t| write_joints(w, t)),
        ("waist.csv", |w, t| write_waist(w, t)),
        ("zmp.csv", |w, t| write_zmp(w, t)),
    ];
    for (name, write) in files {
        let mut w = io::BufWriter::new(std::fs::File::create(dir.join(name))?);
        write(&mut w, t)?;
        w.flush()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Motion, PipelineSettings, plan};
    use hoap_models::Robot;

    #[test]
    fn csv_columns_and_rows() {
        let robot = Robot::hoap1();
        let mut m = crate::motion::three_keyframe_motion(crate::Pose::upright());
        m.keyframes.truncate(2);
        m.keyframes[1].time_s = 0.1;
        let m = Motion::from_toml_str(&m.to_toml_string(), "m").unwrap();
        let p = plan(&robot, &m, &PipelineSettings::default()).unwrap();
        let mut joints = Vec::new();
        write_joints(&mut joints, &p.trajectory).unwrap();
        let text = String::from_utf8(joints).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1 + 51);
        assert!(lines[0].starts_with("time,r_hip_yaw,"));
        assert_eq!(lines[0].split(',').count(), 21);
        assert_eq!(lines[1].split(',').count(), 21);
        assert!(lines[2].starts_with("0.002,"));
        let mut waist = Vec::new();
        write_waist(&mut waist, &p.trajectory).unwrap();
        let waist = String::from_utf8(waist).unwrap();
        let row: Vec<f64> = waist
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        assert!((row[3] - 0.215).abs() < 1e-6, "waist height {row:?}");
    }
}
