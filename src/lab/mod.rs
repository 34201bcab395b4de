//! Measured laboratory data (UCS, triaxial, Brazilian tests) and the macro
//! properties derived from it (UCS, T, E, ν, c, φ).
