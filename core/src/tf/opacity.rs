//! vtkPiecewiseFunction's evaluation of opacity nodes with midpoint and sharpness.
