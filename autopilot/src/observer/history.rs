//! The short history that lets a late measurement be fused at its own stamp: one node per
//! interval of constant applied thrust and per accepted measurement, each with the filter
//! state just after it, so the filter can go back to the node before a late stamp, fuse the
//! measurement there and re-propagate to the present with the recorded thrust (re-applying
//! the measurements it had already fused in between).

use super::model::{Cov, State};
use crate::frames::{ForceBody, PoseNed};
use crate::time::Instant;
use nalgebra::Matrix3;
use std::collections::VecDeque;

/// Nodes kept at most, whatever the horizon (bounds memory and the cost of one replay).
const MAX_NODES: usize = 2048;

/// The filter at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Node {
    /// When.
    pub t: Instant,
    /// State just after the measurement at `t` (if any).
    pub x: State,
    /// Covariance just after the measurement at `t` (if any).
    pub p: Cov,
    /// The applied τ from `t` until the next node (or the present).
    pub tau: ForceBody,
    /// The accepted measurement fused at `t`, with the noise covariance it was fused with.
    pub measurement: Option<(PoseNed, Matrix3<f64>)>,
}

/// Nodes in time order, oldest first.
#[derive(Debug, Clone, Default)]
pub(super) struct History {
    nodes: VecDeque<Node>,
}

impl History {
    /// Forgets everything.
    pub fn clear(&mut self) {
        self.nodes.clear();
    }

    /// The newest node.
    pub fn last_mut(&mut self) -> Option<&mut Node> {
        self.nodes.back_mut()
    }

    /// The newest node.
    pub fn last(&self) -> Option<&Node> {
        self.nodes.back()
    }

    /// Appends a node (its time must not be before the newest one's).
    pub fn push(&mut self, node: Node) {
        self.nodes.push_back(node);
        while self.nodes.len() > MAX_NODES {
            self.nodes.pop_front();
        }
    }

    /// Drops nodes no longer needed for stamps at or after `horizon`: keeps the newest node
    /// at or before it.
    pub fn prune(&mut self, horizon: Instant) {
        while self.nodes.len() > 1 && self.nodes.get(1).is_some_and(|n| n.t <= horizon) {
            self.nodes.pop_front();
        }
    }

    /// Index of the newest node at or before `t`.
    pub fn index_at_or_before(&self, t: Instant) -> Option<usize> {
        // Nodes are few (tens): a reverse linear scan is enough.
        self.nodes.iter().rposition(|n| n.t <= t)
    }

    /// The node at `i`.
    pub fn get(&self, i: usize) -> Option<&Node> {
        self.nodes.get(i)
    }

    /// The node at `i`, mutably.
    pub fn get_mut(&mut self, i: usize) -> Option<&mut Node> {
        self.nodes.get_mut(i)
    }

    /// Inserts `node` at `i` (after older nodes).
    pub fn insert(&mut self, i: usize, node: Node) {
        self.nodes.insert(i, node);
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
}
