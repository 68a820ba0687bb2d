"""Studies of torque distribution beyond one trajectory: workspace maps (:mod:`.maps`)."""
