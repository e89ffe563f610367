# server targets
