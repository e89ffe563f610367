# common targets
