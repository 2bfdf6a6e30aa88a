//! [`RouteStream`]: which route an environment drives next, and with which episode seed.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use lfdnav_core::episode::derive_seed;

/// The stream index under which a [`RouteStream`] draws its routes.
const ROUTE_STREAM: u64 = 0x0E0_7E5;

/// The seeded sequence of episodes of one environment: episode `k` drives a route drawn
/// uniformly from `n_routes` and has the episode seed (sonar noise, slip) `seed` for `k = 0` and
/// [`derive_seed`]`(seed, k)` after. So the first episode after a reset with seed `s` is the one
/// that `Episode::new(.., s, ..)` on that route runs, and environment `i` of a vector seeded `s`
/// (seed `s + i`, Gymnasium's rule) runs the same episodes whatever the number of environments.
///
/// ```
/// use lfdnav::sim::RouteStream;
/// let (mut a, mut b) = (RouteStream::new(7), RouteStream::new(7));
/// let first = a.next_episode(80);
/// assert_eq!(first.1, 7);
/// assert_eq!(first, b.next_episode(80));
/// let second = a.next_episode(80);
/// assert!(second.0 < 80 && second.1 != 7);
/// ```
#[derive(Debug, Clone)]
pub struct RouteStream {
    seed: u64,
    episode: u64,
    routes: ChaCha8Rng,
}

impl RouteStream {
    /// The stream of seed `seed`, before its first episode.
    pub fn new(seed: u64) -> Self {
        RouteStream { seed, episode: 0, routes: ChaCha8Rng::seed_from_u64(derive_seed(seed, ROUTE_STREAM)) }
    }

    /// The next episode: a route index in `0..n_routes` (0 when `n_routes` is 0) and its seed.
    pub fn next_episode(&mut self, n_routes: usize) -> (usize, u64) {
        let route = if n_routes > 1 { self.routes.random_range(0..n_routes) } else { 0 };
        let seed = if self.episode == 0 { self.seed } else { derive_seed(self.seed, self.episode) };
        self.episode += 1;
        (route, seed)
    }
}
