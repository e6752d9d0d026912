"""Vehicle math-model development (seed section IX): trim sweeps, derivatives and modes, time and
frequency responses, the linear twin, comparison with data, and the model report."""
