# Route planning from a trained model and demo helpers (filled in by the demo work).
