"""Generated code of a task on disk: the folder, its manifest, and the gate over it."""
