"""Reference solutions for instructors: one module per worksheet, the functions the
students are asked to write. Kept apart from the worksheets; not imported by them."""
