"""MBMAP projects: the project model (robot + trajectories + results), the robot description
(JSON), the HDF5 project file, the headless runner, CSV import/export and the `mbmap` command
line. Imports engine/ and module_library/, never Qt.

Public entry points: `projects.project` (Project, TrajectorySpec, default_trajectory_spec,
fingerprint), `projects.robot_json`, `projects.h5file` (save_project, load_project,
read_result), `projects.runner` (run_trajectory, run_project), `projects.csv_io`,
`projects.cli` (main).
"""
