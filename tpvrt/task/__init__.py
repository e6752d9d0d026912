"""Task block (seed section IV): scene and task files, command generator, cue generator."""
