//! Map file formats, one module per format, each a parse + write pair.

pub mod movingai;
