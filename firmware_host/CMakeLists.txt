# firmware_host: filled in by its owner
