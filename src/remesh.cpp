// The pipeline (being written).
