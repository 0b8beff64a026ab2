# toolpath: filled in by its owner
