//! The HOAP-1 humanoid: its URDF description, forward kinematics, whole-body
//! centre of mass and Kajita's analytic 6-DOF leg inverse kinematics.
