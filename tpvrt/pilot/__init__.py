"""Pilot block (seed section V): decision-making and the nested-loop controller."""
