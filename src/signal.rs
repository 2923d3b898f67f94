//! Excitation signals `d(t)`.
