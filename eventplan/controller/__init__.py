"""The reference controller of a task: paths, continuous laws, synchronisation."""
