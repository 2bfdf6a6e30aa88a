//! [`SharedWorld`]: one world of a map set whose worlds are shared by `Arc`.

use std::ops::Deref;
use std::sync::Arc;

use lfdnav_core::World;

/// One world of a set of worlds shared by `Arc` (as [`crate::loaded::LoadedSet::worlds`]): what
/// an [`lfdnav_core::episode::Episode`] that owns its world holds, without copying the world.
///
/// ```
/// use std::sync::Arc;
/// use lfdnav::core::{OccupancyGrid, SonarConfig, World};
/// use lfdnav::sim::SharedWorld;
/// let worlds = Arc::new(vec![World::new(OccupancyGrid::new(5, 4), SonarConfig::default()).unwrap()]);
/// let w = SharedWorld::new(worlds.clone(), 0).unwrap();
/// assert_eq!((w.grid().width(), w.grid().height(), w.map()), (5, 4, 0));
/// assert!(SharedWorld::new(worlds, 1).is_none());
/// ```
#[derive(Debug, Clone)]
pub struct SharedWorld {
    worlds: Arc<Vec<World>>,
    map: usize,
}

impl SharedWorld {
    /// World `map` of `worlds`; `None` when there is no such map.
    pub fn new(worlds: Arc<Vec<World>>, map: usize) -> Option<Self> {
        (map < worlds.len()).then_some(SharedWorld { worlds, map })
    }

    /// The map's index in the set.
    pub fn map(&self) -> usize {
        self.map
    }
}

impl Deref for SharedWorld {
    type Target = World;
    fn deref(&self) -> &World {
        &self.worlds[self.map]
    }
}
