"""Studies of torque distribution beyond one trajectory: workspace maps (:mod:`.maps`), and many
closed-loop runs under uncertainty (:mod:`.montecarlo`) on an engine that runs a study's tasks on
local worker processes or an existing Dask cluster (:mod:`.execution`)."""
