//! The machinery of a run, shared by the library and the experiments: the typed settings
//! ([`settings`]), the documented limits on the counts a run is given ([`limits`]) and the journal
//! that keeps a long run's finished seeds ([`journal`]).

pub mod journal;
pub mod limits;
pub mod settings;
