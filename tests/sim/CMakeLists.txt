# simulator (owned by the sim helper)
