"""Vehicle block: FCS -> force-and-moment model -> 6-DOF equations of motion + ground contact."""
