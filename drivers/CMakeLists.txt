# drivers: filled in by its owner
