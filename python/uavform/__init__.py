"""uavform: consensus-based 3-D formation control of fixed-wing UAVs."""
