//! The fill-reducing order of a network's nodes for the block factorisation.
//!
//! Exact minimum degree: a string network is chains joined at a few nodes, with at most a
//! handful of neighbours per node, so the elimination graph itself stays small and is
//! updated explicitly (no quotient graph, no approximate degrees). Measured against faer's
//! AMD, which this replaced: on the full model (819 free nodes) the factor has 1,354
//! off-diagonal blocks instead of 1,355, the trivial model's (697) 752 as before, the
//! 456-node scene's 775 instead of 776; with the ties broken as below, the mean path of a
//! node up the elimination tree (what a contact toggle refactorises) is 20.6 instead of 37.9
//! nodes on the full model, 66 instead of 84 on the trivial one and 16.2 instead of 25.1 on
//! the 456-node scene. Nested dissection by level structures (George and Liu 1981, ch. 8)
//! was tried too: paths of 21.4 nodes on the 456-node scene, but 1,434 off-diagonal blocks
//! instead of 775 and 6.6 times the block products of a full factorisation.
//!
//! Each node's neighbours are a small sorted vector and the nodes wait in a bucket per
//! degree: a B-tree per node and a binary heap, as first written, made the ordering about
//! three times slower and a solver's set-up about 1.6 times (docs/speed.md, "The node
//! ordering"). The order is the same, tie for tie (the test below keeps the first version
//! as its oracle).

use std::collections::{BTreeSet, VecDeque};

/// Above this many neighbours a node's set is a B-tree instead of a sorted vector.
const FEW: usize = 32;

/// A node's neighbours in the elimination graph, as a set iterated in ascending order.
/// String networks give nearly every node two or three, which a sorted vector holds in
/// place, searched and shifted without following pointers; a node many others join (a hub
/// of a hand-written scene) becomes a B-tree, so that losing each eliminated neighbour
/// costs O(log d), not O(d).
enum Neighbours {
    Few(Vec<usize>),
    Many(BTreeSet<usize>),
}

impl Neighbours {
    /// The set of `sorted` (ascending, no repeats), in the form its size calls for.
    fn new(sorted: Vec<usize>) -> Neighbours {
        if sorted.len() > FEW {
            Neighbours::Many(sorted.into_iter().collect())
        } else {
            Neighbours::Few(sorted)
        }
    }

    fn len(&self) -> usize {
        match self {
            Neighbours::Few(v) => v.len(),
            Neighbours::Many(s) => s.len(),
        }
    }

    fn remove(&mut self, node: usize) {
        match self {
            Neighbours::Few(v) => {
                if let Ok(i) = v.binary_search(&node) {
                    v.remove(i);
                }
            }
            Neighbours::Many(s) => {
                s.remove(&node);
            }
        }
    }

    /// Adds every node of `nodes` but `except`.
    fn extend(&mut self, nodes: &[usize], except: usize) {
        match self {
            Neighbours::Few(v) => {
                for &w in nodes.iter().filter(|&&w| w != except) {
                    if let Err(i) = v.binary_search(&w) {
                        v.insert(i, w);
                    }
                }
                if v.len() > FEW {
                    *self = Neighbours::new(std::mem::take(v));
                }
            }
            Neighbours::Many(s) => s.extend(nodes.iter().copied().filter(|&w| w != except)),
        }
    }

    /// The neighbours in ascending order, leaving the set empty.
    fn take(&mut self) -> Vec<usize> {
        match std::mem::replace(self, Neighbours::Few(Vec::new())) {
            Neighbours::Few(v) => v,
            Neighbours::Many(s) => s.into_iter().collect(),
        }
    }
}

/// Minimum degree on the elimination graph: eliminate a node with the fewest neighbours,
/// join its neighbours to one another, repeat. Among nodes of equal degree the one whose
/// neighbours last changed earliest goes first (the lowest index among untouched nodes): the
/// ends of every chain are then peeled in turn rather than one chain end to end, which roots
/// the elimination tree near the chains' middles and halves the paths up it.
///
/// `neighbours[i]` lists node i's neighbours, sorted, without i. Returns the order as
/// new index -> node. Deterministic: it depends only on the graph and its numbering.
pub fn minimum_degree(neighbours: &[Vec<usize>]) -> Vec<usize> {
    let n = neighbours.len();
    let mut adj: Vec<Neighbours> = neighbours.iter().cloned().map(Neighbours::new).collect();
    // When each node's neighbours last changed: a queued entry with another stamp is stale.
    // Stamps are never reused, so an eliminated node's live entry is the one that was popped.
    let mut changed: Vec<usize> = (0..n).collect();
    let mut clock = n;
    let mut queue = DegreeQueue::default();
    for (i, a) in adj.iter().enumerate() {
        queue.push(a.len(), i, i);
    }
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let (stamp, v) = queue
            .pop()
            .expect("every node not yet ordered has a live entry");
        if stamp != changed[v] {
            continue;
        }
        order.push(v);
        let clique = adj[v].take();
        for &u in &clique {
            adj[u].remove(v);
            adj[u].extend(&clique, u);
            clock += 1;
            changed[u] = clock;
            queue.push(adj[u].len(), clock, u);
        }
    }
    order
}

/// The nodes waiting to be eliminated, by degree and then by stamp: a bucket of entries
/// (stamp, node) per degree. Every entry is pushed with a larger stamp than all before it,
/// so each bucket, first in first out, is in stamp order, and the front of the lowest
/// non-empty bucket is the least (degree, stamp), as a binary heap would give it, in O(1)
/// instead of O(log entries).
#[derive(Default)]
struct DegreeQueue {
    buckets: Vec<VecDeque<(usize, usize)>>,
    /// No bucket below this one holds an entry.
    lowest: usize,
}

impl DegreeQueue {
    fn push(&mut self, degree: usize, stamp: usize, node: usize) {
        if degree >= self.buckets.len() {
            self.buckets.resize_with(degree + 1, VecDeque::new);
        }
        self.buckets[degree].push_back((stamp, node));
        self.lowest = self.lowest.min(degree);
    }

    /// The entry of least degree, and among those of least stamp.
    fn pop(&mut self) -> Option<(usize, usize)> {
        while self.lowest < self.buckets.len() {
            if let Some(entry) = self.buckets[self.lowest].pop_front() {
                return Some(entry);
            }
            self.lowest += 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    fn graph(n: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
        let mut nb = vec![Vec::new(); n];
        for &(a, b) in edges {
            nb[a].push(b);
            nb[b].push(a);
        }
        for v in &mut nb {
            v.sort_unstable();
            v.dedup();
        }
        nb
    }

    /// Edges the elimination in `order` adds to the graph (the fill of the factor).
    fn fill(neighbours: &[Vec<usize>], order: &[usize]) -> usize {
        let mut adj: Vec<BTreeSet<usize>> = neighbours
            .iter()
            .map(|v| v.iter().copied().collect())
            .collect();
        let mut added = 0;
        for &v in order {
            let nb: Vec<usize> = std::mem::take(&mut adj[v]).into_iter().collect();
            for &a in &nb {
                adj[a].remove(&v);
            }
            for (i, &a) in nb.iter().enumerate() {
                for &b in &nb[i + 1..] {
                    if adj[a].insert(b) {
                        adj[b].insert(a);
                        added += 1;
                    }
                }
            }
        }
        added
    }

    fn is_permutation(order: &[usize], n: usize) -> bool {
        let mut seen = vec![false; n];
        order.len() == n
            && order
                .iter()
                .all(|&v| v < n && !std::mem::replace(&mut seen[v], true))
    }

    /// The ordering as it was written before the small sets (every node's neighbours a
    /// B-tree), kept as the oracle: the factor's rounding depends on the order, so the new
    /// sets must give the same one, tie for tie.
    fn minimum_degree_with_btrees(neighbours: &[Vec<usize>]) -> Vec<usize> {
        let n = neighbours.len();
        let mut adj: Vec<BTreeSet<usize>> = neighbours
            .iter()
            .map(|v| v.iter().copied().collect())
            .collect();
        let mut done = vec![false; n];
        let mut changed: Vec<usize> = (0..n).collect();
        let mut clock = n;
        let mut heap: BinaryHeap<Reverse<(usize, usize, usize)>> =
            (0..n).map(|i| Reverse((adj[i].len(), i, i))).collect();
        let mut order = Vec::with_capacity(n);
        while let Some(Reverse((_, stamp, v))) = heap.pop() {
            if done[v] || stamp != changed[v] {
                continue;
            }
            done[v] = true;
            order.push(v);
            let clique: Vec<usize> = std::mem::take(&mut adj[v]).into_iter().collect();
            for &u in &clique {
                adj[u].remove(&v);
                adj[u].extend(clique.iter().copied().filter(|&w| w != u));
                clock += 1;
                changed[u] = clock;
                heap.push(Reverse((adj[u].len(), clock, u)));
            }
        }
        order
    }

    #[test]
    fn the_small_sets_order_as_the_btrees_did() {
        use rand::rngs::ChaCha8Rng;
        use rand::{RngExt, SeedableRng};
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        for case in 0..300 {
            // Chains joined at random junctions, as a string network is, plus random chords
            // (up to dense graphs, whose elimination cliques pass `FEW` and turn B-trees) and,
            // in some cases, a hub joined to a random share of the nodes.
            let n = rng.random_range(1..200);
            let mut edges = Vec::new();
            for i in 1..n {
                let j = if rng.random_range(0..5) == 0 {
                    rng.random_range(0..i)
                } else {
                    i - 1
                };
                edges.push((i, j));
            }
            let chords = rng.random_range(0..=n * (case % 4));
            for _ in 0..chords {
                let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                if a != b {
                    edges.push((a, b));
                }
            }
            if case % 3 == 0 {
                let hub = rng.random_range(0..n);
                for i in 0..n {
                    if i != hub && rng.random_range(0..3) != 0 {
                        edges.push((hub, i));
                    }
                }
            }
            let nb = graph(n, &edges);
            assert_eq!(
                minimum_degree(&nb),
                minimum_degree_with_btrees(&nb),
                "case {case}: {n} nodes, {} edges",
                edges.len()
            );
        }
    }

    #[test]
    fn a_tree_is_ordered_without_fill() {
        // A forest of branching chains, numbered so that the lowest index is not a leaf: a
        // tree always has a leaf, and eliminating one joins nothing.
        let mut edges = Vec::new();
        for i in 1..60 {
            edges.push((i, if i % 9 == 0 { i / 3 } else { i - 1 }));
        }
        edges.extend([(60, 61), (61, 62)]);
        let nb = graph(64, &edges);
        let order = minimum_degree(&nb);
        assert!(is_permutation(&order, 64));
        assert_eq!(fill(&nb, &order), 0);
    }

    #[test]
    fn a_cycle_takes_the_fewest_chords_that_triangulate_it() {
        // Any elimination of a cycle of n nodes adds at least n - 3 edges (a triangulated
        // n-gon has n - 3 chords); minimum degree adds exactly that many.
        for n in [3, 4, 5, 17, 100] {
            let edges: Vec<_> = (0..n).map(|i| (i, (i + 1) % n)).collect();
            let nb = graph(n, &edges);
            let order = minimum_degree(&nb);
            assert!(is_permutation(&order, n));
            assert_eq!(fill(&nb, &order), n - 3, "cycle of {n}");
        }
    }

    #[test]
    fn a_path_is_peeled_from_both_ends() {
        // Ties go to the node whose neighbours changed first, so the two ends alternate and the
        // last node eliminated (the elimination tree's root) is the middle one.
        let nb = graph(9, &(0..8).map(|i| (i, i + 1)).collect::<Vec<_>>());
        assert_eq!(minimum_degree(&nb), [0, 8, 1, 7, 2, 6, 3, 5, 4]);
    }

    #[test]
    fn a_hub_goes_after_its_leaves() {
        // A star: every leaf has degree 1 and the hub all the others, so the leaves go first
        // in index order and the hub last, without fill. With 200,000 leaves this also
        // guards the cost: updating the hub as a sorted vector took O(leaves^2).
        let leaves = 200_000;
        let edges: Vec<_> = (1..=leaves).map(|i| (0, i)).collect();
        let order = minimum_degree(&graph(leaves + 1, &edges));
        assert_eq!(order.len(), leaves + 1);
        assert!(order[..leaves].iter().zip(1..).all(|(&v, i)| v == i));
        assert_eq!(order[leaves], 0);
    }

    #[test]
    fn isolated_nodes_and_an_empty_graph_are_ordered() {
        assert!(minimum_degree(&[]).is_empty());
        let nb = graph(5, &[(1, 3)]);
        let order = minimum_degree(&nb);
        assert!(is_permutation(&order, 5));
        assert_eq!(fill(&nb, &order), 0);
    }
}
