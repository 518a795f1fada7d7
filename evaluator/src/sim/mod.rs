//! The rapier3d simulation of HOAP-1: multibody robot with position servos, floor, ball, box, sensors, fall detection.
