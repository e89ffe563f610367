# client targets
