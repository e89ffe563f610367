# proto targets
