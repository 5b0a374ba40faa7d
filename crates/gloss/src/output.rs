//! Writing frames: PNG (8-bit, encoded per the scene) or EXR (linear float), by extension.
