"""Loop analysis: margins at every crossing, peaks by two methods, closed-loop poles, step responses."""
