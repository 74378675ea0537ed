"""fingerwalk's trainer: turns a dataset file written by `fingerwalk dataset`
into the movement and pose networks (ONNX + metadata) in `models/`."""
