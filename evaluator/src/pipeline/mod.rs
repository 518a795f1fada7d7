//! The pose-to-motion pipeline of the paper (sections 3.2 to 3.5): poses, motion files, desired ZMP, Nishiwaki balance, trajectories.
