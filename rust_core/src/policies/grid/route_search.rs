use rand::seq::SliceRandom;
use rand::Rng;

use crate::interrupt::Poll;
use crate::Result;

/// A team routing problem: which UAV visits which targets in which order. Each target is
/// visited by at most one UAV; `value[u][t]` (bits) is what UAV `u` gains there, `start[u][t]`
/// the path length (m) from UAV `u` to target `t`, `between[u][a][b]` from target `a` to `b`
/// for UAV `u` (`INFINITY`: unreachable), and `horizon` (m) the distance per UAV over which
/// information is rewarded. Only pairs with value > 0 and finite lengths are visited.
#[derive(Debug, Clone)]
pub struct RouteProblem {
    /// `value[u][t]`: bits UAV `u` gains at target `t`.
    pub value: Vec<Vec<f64>>,
    /// `start[u][t]`: path length from UAV `u` to target `t`, m.
    pub start: Vec<Vec<f64>>,
    /// `between[u][a][b]`: path length from target `a` to `b` for UAV `u`, m.
    pub between: Vec<Vec<Vec<f64>>>,
    /// Distance per UAV over which information is rewarded, m.
    pub horizon: f64,
}

impl RouteProblem {
    /// The cost of UAV `u` flying `route`: Σₖ V_{tₖ} · (dₖ − horizon), dₖ = L(start, t₀) + … +
    /// L(tₖ₋₁, tₖ) the distance flown when visit k is reached. Minimising it maximises
    /// Σ V · (horizon − d), the area under the entropy-removed-vs-distance curve up to the
    /// horizon, which a distance budget rewards: the most information earliest, and each target
    /// to the UAV that gains most there. (Without the horizon the sum Σ V · d alone would give a
    /// target to the UAV that gains *least*, since its V weighs the distance less.)
    pub fn route_cost(&self, u: usize, route: &[usize]) -> f64 {
        let mut flown = 0.0;
        let mut cost = 0.0;
        let mut from: Option<usize> = None;
        for &t in route {
            flown += match from {
                None => self.start[u][t],
                Some(a) => self.between[u][a][t],
            };
            cost += self.value[u][t] * (flown - self.horizon);
            from = Some(t);
        }
        cost
    }

    /// The summed cost of every UAV's route.
    pub fn cost(&self, routes: &[Vec<usize>]) -> f64 {
        routes
            .iter()
            .enumerate()
            .map(|(u, r)| self.route_cost(u, r))
            .sum()
    }

    fn visitable(&self, u: usize, t: usize) -> bool {
        self.value[u][t] > 0.0 && self.start[u][t].is_finite()
    }

    /// The cheapest place (UAV, position, cost increase) to insert `t` into `routes`; `poll`
    /// counts a unit of work per visit of each route tried.
    fn cheapest_insertion(
        &self,
        routes: &[Vec<usize>],
        t: usize,
        poll: &mut Poll,
    ) -> Result<Option<(usize, usize, f64)>> {
        let mut best: Option<(usize, usize, f64)> = None;
        let mut trial = Vec::new();
        for (u, route) in routes.iter().enumerate() {
            if !self.visitable(u, t) {
                continue;
            }
            let before = self.route_cost(u, route);
            poll.work((route.len() + 1).pow(2))?;
            for pos in 0..=route.len() {
                trial.clear();
                trial.extend_from_slice(&route[..pos]);
                trial.push(t);
                trial.extend_from_slice(&route[pos..]);
                let delta = self.route_cost(u, &trial) - before;
                if delta.is_finite() && best.is_none_or(|(_, _, d)| delta < d) {
                    best = Some((u, pos, delta));
                }
            }
        }
        Ok(best)
    }

    /// Moves a visit to its cheapest place and reverses route segments (2-opt) while either
    /// lowers the cost. Interrupted (`poll`), `routes` are left incomplete (a visit may be out).
    fn improve(&self, routes: &mut [Vec<usize>], poll: &mut Poll) -> Result<()> {
        const EPS: f64 = 1e-9;
        for _ in 0..100 {
            let mut improved = false;
            // Relocate: take each visit out and put it back where it costs least.
            for u in 0..routes.len() {
                let mut i = 0;
                while i < routes[u].len() {
                    let t = routes[u][i];
                    let with = self.cost(routes);
                    routes[u].remove(i);
                    let without = self.cost(routes);
                    match self.cheapest_insertion(routes, t, poll)? {
                        Some((v, pos, delta)) if without + delta < with - EPS => {
                            routes[v].insert(pos, t);
                            improved = true;
                        }
                        _ => routes[u].insert(i, t),
                    }
                    i += 1;
                }
            }
            // 2-opt within each route.
            for (u, route) in routes.iter_mut().enumerate() {
                poll.work(route.len().pow(3))?;
                for i in 0..route.len() {
                    for j in i + 1..route.len() {
                        let before = self.route_cost(u, route);
                        route[i..=j].reverse();
                        if self.route_cost(u, route) < before - EPS {
                            improved = true;
                        } else {
                            route[i..=j].reverse();
                        }
                    }
                }
            }
            if !improved {
                break;
            }
        }
        Ok(())
    }

    /// Near-optimal routes: `restarts` constructions by cheapest insertion (the first in
    /// decreasing order of the best value a UAV gets from the target, the others in random
    /// orders from `rng`), each improved by `improve`; the cheapest is kept.
    /// `poll` counts the work ([`Error::Interrupted`](crate::Error::Interrupted) when it stops,
    /// `rng` then advanced part-way).
    pub fn solve<R: Rng>(
        &self,
        restarts: usize,
        rng: &mut R,
        poll: &mut Poll,
    ) -> Result<Vec<Vec<usize>>> {
        let num_uavs = self.value.len();
        let num_targets = self.value.first().map_or(0, Vec::len);
        let best_value = |t: usize| {
            (0..num_uavs)
                .filter(|&u| self.visitable(u, t))
                .map(|u| self.value[u][t])
                .fold(0.0, f64::max)
        };
        let mut order: Vec<usize> = (0..num_targets).filter(|&t| best_value(t) > 0.0).collect();
        order.sort_by(|&a, &b| best_value(b).total_cmp(&best_value(a)).then(a.cmp(&b)));
        let mut best: Option<(f64, Vec<Vec<usize>>)> = None;
        for restart in 0..restarts.max(1) {
            if restart > 0 {
                order.shuffle(rng);
            }
            let mut routes = vec![Vec::new(); num_uavs];
            for &t in &order {
                if let Some((u, pos, _)) = self.cheapest_insertion(&routes, t, poll)? {
                    routes[u].insert(pos, t);
                }
            }
            self.improve(&mut routes, poll)?;
            let cost = self.cost(&routes);
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((cost, routes));
            }
        }
        Ok(best
            .map(|(_, r)| r)
            .unwrap_or_else(|| vec![Vec::new(); num_uavs]))
    }
}
