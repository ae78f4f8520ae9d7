//! The shared ancestry tree of particle trajectories (GMapping's `TNode`): a particle holds
//! the index of its newest node, so resampling copies an index, not a history.

/// One step of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TNode {
    /// The center point visited (index into the frame's centers); `None` for a gap step.
    pub center: Option<u32>,
    /// Position and radius `[x, y, r]` in image pixels.
    pub pose: [f64; 3],
    /// Index of the model path point this step matched.
    pub model_index: u32,
    /// The previous step, `None` for a start.
    pub parent: Option<u32>,
}

/// An arena of trajectory nodes; nodes are never removed while a filter runs.
#[derive(Debug, Clone, Default)]
pub struct Tree {
    nodes: Vec<TNode>,
}

impl Tree {
    /// An empty tree.
    pub fn new() -> Self {
        Tree::default()
    }

    /// Adds a node and returns its index.
    pub fn push(&mut self, node: TNode) -> u32 {
        self.nodes.push(node);
        (self.nodes.len() - 1) as u32
    }

    /// The node at `index`.
    pub fn get(&self, index: u32) -> &TNode {
        &self.nodes[index as usize]
    }

    /// Number of nodes stored.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node is stored.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The trajectory ending at `leaf`, oldest first.
    pub fn walk(&self, leaf: u32) -> Vec<TNode> {
        let mut out = Vec::new();
        let mut at = Some(leaf);
        while let Some(i) = at {
            let n = self.nodes[i as usize];
            out.push(n);
            at = n.parent;
        }
        out.reverse();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_share_their_ancestry() {
        let mut t = Tree::new();
        let node = |c: u32, parent: Option<u32>| TNode {
            center: Some(c),
            pose: [c as f64, 0.0, 1.0],
            model_index: c,
            parent,
        };
        let root = t.push(node(0, None));
        let a = t.push(node(1, Some(root)));
        let b1 = t.push(node(2, Some(a)));
        let b2 = t.push(node(3, Some(a)));
        assert_eq!(t.len(), 4);
        let w1: Vec<_> = t.walk(b1).iter().map(|n| n.center.unwrap()).collect();
        let w2: Vec<_> = t.walk(b2).iter().map(|n| n.center.unwrap()).collect();
        assert_eq!(w1, vec![0, 1, 2]);
        assert_eq!(w2, vec![0, 1, 3]);
    }
}
