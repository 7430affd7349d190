//! A pre-scan of a pickle's opcodes that bounds what decoding it would build, before
//! `serde-pickle` is called.
//!
//! `serde-pickle` converts its stack machine's values into a [`serde_pickle::Value`] tree by
//! recursion and copies a memoised value at every reference to it. A 20 KB pickle of nested
//! lists therefore overflows the stack (a crash, not an error), and a few hundred bytes that put
//! a list into the memo and reference it twice per level (`[x, x]`, `[[x, x], [x, x]]`, …)
//! expand to 2^depth values. The scan replays the opcodes with no values, only the shape: each
//! value is a node whose children are the values put into it, a memo entry names a node, and
//! the depth and the expanded size (memo references counted at each use, as decoding copies
//! them) are the longest path and the path count below the root, computed without recursion.
//!
//! The opcode set and argument lengths are those of the pickle protocols 0–5 that
//! `serde-pickle` 1.2 reads (Python's `pickletools` lists them); where the scan cannot follow
//! the stream (an unknown opcode, a truncated argument, a stack underflow, a missing memo entry)
//! decoding would fail too, and the scan reports where.

use std::collections::HashMap;

/// The deepest nesting of containers a decoded pickle may have. A networkx graph nests five
/// levels (graph dict → `_adj` → node → neighbour → edge attributes); `serde-pickle` recurses
/// once per level, so 100 levels stay far inside a 2 MiB thread stack.
pub const MAX_PICKLE_DEPTH: u32 = 100;

/// The most values a decoded pickle may expand to (memo references counted at each use). A
/// networkx graph takes about 17 values per node (its `point` tuple, its adjacency entries), so
/// this admits graphs of ~60 000 nodes, far above Matterport3D's (a few thousand), and keeps
/// serde-pickle's decoding to a few hundred MiB (the fuzzer saw 3 GiB of resident memory with
/// a bound of 4 M).
pub const MAX_PICKLE_VALUES: u64 = 1_000_000;

/// What the scan measured: the decoded value's nesting depth (a scalar is 1) and its number of
/// values with memo references expanded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PickleShape {
    /// Longest chain of containers from the root to a leaf, the leaf included.
    pub depth: u32,
    /// Values in the decoded tree, saturating at `u64::MAX`.
    pub values: u64,
}

/// A node of the shape graph: the values directly inside one value.
type Children = Vec<u32>;

/// The scanner's state: the shape graph, the stack (`None` is a MARK) and the memo.
struct Scan<'a> {
    bytes: &'a [u8],
    pos: usize,
    nodes: Vec<Children>,
    stack: Vec<Option<u32>>,
    memo: HashMap<u64, u32>,
}

/// Replays `bytes`' opcodes and returns the shape of the value they decode to.
///
/// # Errors
/// A message naming the byte offset where the stream cannot be followed, or saying that the
/// structure contains itself (decoding refuses recursive structures too).
pub fn scan_pickle(bytes: &[u8]) -> Result<PickleShape, String> {
    let mut scan = Scan {
        bytes,
        pos: 0,
        nodes: Vec::new(),
        stack: Vec::new(),
        memo: HashMap::new(),
    };
    let root = scan.run()?;
    shape_of(&scan.nodes, root)
}

impl Scan<'_> {
    fn fail<T>(&self, what: &str) -> Result<T, String> {
        Err(format!("byte {}: {what}", self.pos))
    }

    fn take(&mut self, n: u64) -> Result<&[u8], String> {
        let n = usize::try_from(n)
            .ok()
            .filter(|&n| n <= self.bytes.len() - self.pos);
        let Some(n) = n else {
            return self.fail("argument runs past the end of the file");
        };
        let slice = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(slice)
    }

    fn le(&mut self, n: u64) -> Result<u64, String> {
        Ok(self
            .take(n)?
            .iter()
            .rev()
            .fold(0_u64, |acc, &b| (acc << 8) | u64::from(b)))
    }

    fn line(&mut self) -> Result<&[u8], String> {
        let rest = &self.bytes[self.pos..];
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            return self.fail("line argument without a newline");
        };
        self.pos += end + 1;
        Ok(&rest[..end])
    }

    /// A length-prefixed argument: `n` bytes of little-endian length, then the data. A 4-byte
    /// length is signed where `signed` (BINSTRING, LONG4).
    fn counted(&mut self, n: u64, signed: bool) -> Result<(), String> {
        let len = self.le(n)?;
        if signed && len >= 1 << 31 {
            return self.fail("negative length");
        }
        self.take(len).map(|_| ())
    }

    fn node(&mut self, children: Children) -> u32 {
        self.nodes.push(children);
        (self.nodes.len() - 1) as u32
    }

    fn push_new(&mut self, children: Children) {
        let id = self.node(children);
        self.stack.push(Some(id));
    }

    fn pop(&mut self) -> Result<u32, String> {
        match self.stack.pop() {
            Some(Some(id)) => Ok(id),
            Some(None) => self.fail("a MARK where a value was expected"),
            None => self.fail("stack underflow"),
        }
    }

    fn pop_mark(&mut self) -> Result<Children, String> {
        let Some(mark) = self.stack.iter().rposition(Option::is_none) else {
            return self.fail("no MARK on the stack");
        };
        let items = self
            .stack
            .split_off(mark + 1)
            .into_iter()
            .flatten()
            .collect();
        self.stack.pop();
        Ok(items)
    }

    /// Adds `items` to the container on top of the stack.
    fn extend_top(&mut self, items: Children) -> Result<(), String> {
        match self.stack.last() {
            Some(Some(top)) => {
                self.nodes[*top as usize].extend(items);
                Ok(())
            }
            _ => self.fail("no container on the stack to add to"),
        }
    }

    fn memo_put(&mut self, id: u64) -> Result<(), String> {
        match self.stack.last() {
            Some(Some(top)) => {
                self.memo.insert(id, *top);
                Ok(())
            }
            _ => self.fail("nothing on the stack to memoise"),
        }
    }

    fn memo_get(&mut self, id: u64) -> Result<(), String> {
        match self.memo.get(&id) {
            Some(&node) => {
                self.stack.push(Some(node));
                Ok(())
            }
            None => self.fail(&format!("memo entry {id} is missing")),
        }
    }

    /// The memo index of a PUT/GET opcode: a decimal line (`p`, `g`), one byte (`q`, `h`),
    /// four little-endian bytes (`r`, `j`), or the next free index (MEMOIZE).
    fn memo_index(&mut self, op: u8) -> Result<u64, String> {
        match op {
            b'p' | b'g' => self.decimal_line(),
            b'q' | b'h' => self.le(1),
            b'r' | b'j' => self.le(4),
            _ => Ok(self.memo.len() as u64),
        }
    }

    fn decimal_line(&mut self) -> Result<u64, String> {
        let line = self.line()?;
        match std::str::from_utf8(line)
            .ok()
            .and_then(|s| s.trim().parse().ok())
        {
            Some(id) => Ok(id),
            None => self.fail("memo index is not a decimal number"),
        }
    }

    /// Replays opcodes up to STOP; returns the root's node.
    fn run(&mut self) -> Result<u32, String> {
        loop {
            let Some(&op) = self.bytes.get(self.pos) else {
                return self.fail("no STOP opcode (is the file complete?)");
            };
            self.pos += 1;
            match op {
                b'.' => return self.pop(),
                0x80 => self.take(1).map(|_| ())?,
                0x95 => self.take(8).map(|_| ())?,
                b'(' => self.stack.push(None),
                b'0' => {
                    self.stack.pop();
                }
                b'1' => self.pop_mark().map(|_| ())?,
                b'2' => {
                    let top = self.pop()?;
                    let copy = self.nodes[top as usize].clone();
                    self.stack.push(Some(top));
                    self.push_new(copy);
                }
                b'p' | b'q' | b'r' | 0x94 => {
                    let id = self.memo_index(op)?;
                    self.memo_put(id)?;
                }
                b'g' | b'h' | b'j' => {
                    let id = self.memo_index(op)?;
                    self.memo_get(id)?;
                }
                // Scalars.
                b'N' | 0x88 | 0x89 => self.push_new(Vec::new()),
                b'I' | b'L' | b'F' | b'S' | b'V' => {
                    self.line()?;
                    self.push_new(Vec::new());
                }
                b'G' => {
                    self.take(8)?;
                    self.push_new(Vec::new());
                }
                b'J' => {
                    self.take(4)?;
                    self.push_new(Vec::new());
                }
                b'K' => {
                    self.take(1)?;
                    self.push_new(Vec::new());
                }
                b'M' => {
                    self.take(2)?;
                    self.push_new(Vec::new());
                }
                0x8a | b'C' | b'U' | 0x8c => {
                    self.counted(1, false)?;
                    self.push_new(Vec::new());
                }
                0x8b | b'T' => {
                    self.counted(4, true)?;
                    self.push_new(Vec::new());
                }
                b'B' | b'X' => {
                    self.counted(4, false)?;
                    self.push_new(Vec::new());
                }
                0x8d | 0x8e | 0x96 => {
                    self.counted(8, false)?;
                    self.push_new(Vec::new());
                }
                b'c' => {
                    self.line()?;
                    self.line()?;
                    self.push_new(Vec::new());
                }
                // Containers built from the stack.
                b')' | b']' | b'}' | 0x8f => self.push_new(Vec::new()),
                0x85..=0x87 => {
                    let n = usize::from(op - 0x84);
                    let mut items = (0..n).map(|_| self.pop()).collect::<Result<Vec<_>, _>>()?;
                    items.reverse();
                    self.push_new(items);
                }
                b't' | b'l' | b'd' | 0x91 | b'o' => {
                    let items = self.pop_mark()?;
                    self.push_new(items);
                }
                b'i' => {
                    self.line()?;
                    self.line()?;
                    let items = self.pop_mark()?;
                    self.push_new(items);
                }
                b'a' => {
                    let item = self.pop()?;
                    self.extend_top(vec![item])?;
                }
                b's' => {
                    let value = self.pop()?;
                    let key = self.pop()?;
                    self.extend_top(vec![key, value])?;
                }
                b'e' | b'u' | 0x90 => {
                    let items = self.pop_mark()?;
                    self.extend_top(items)?;
                }
                // Objects: their parts become children (an over-estimate of what decoding keeps).
                0x93 | b'R' | 0x81 => {
                    let b = self.pop()?;
                    let a = self.pop()?;
                    self.push_new(vec![a, b]);
                }
                0x92 => {
                    let c = self.pop()?;
                    let b = self.pop()?;
                    let a = self.pop()?;
                    self.push_new(vec![a, b, c]);
                }
                b'b' => {
                    let state = self.pop()?;
                    self.pop()?;
                    self.stack.push(Some(state));
                }
                other => return self.fail(&format!("unsupported opcode 0x{other:02x}")),
            }
        }
    }
}

/// Depth and expanded size below `root`, by an explicit-stack post-order walk.
fn shape_of(nodes: &[Children], root: u32) -> Result<PickleShape, String> {
    const UNSEEN: u8 = 0;
    const OPEN: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![UNSEEN; nodes.len()];
    let mut depth = vec![0_u32; nodes.len()];
    let mut values = vec![0_u64; nodes.len()];
    let mut walk = vec![root];
    while let Some(&v) = walk.last() {
        let vi = v as usize;
        match state[vi] {
            UNSEEN => {
                state[vi] = OPEN;
                for &c in &nodes[vi] {
                    match state[c as usize] {
                        OPEN => return Err("the structure contains itself".into()),
                        UNSEEN => walk.push(c),
                        _ => {}
                    }
                }
            }
            OPEN => {
                walk.pop();
                let children = &nodes[vi];
                depth[vi] = 1 + children
                    .iter()
                    .map(|&c| depth[c as usize])
                    .max()
                    .unwrap_or(0);
                values[vi] = children
                    .iter()
                    .fold(1_u64, |acc, &c| acc.saturating_add(values[c as usize]));
                state[vi] = DONE;
            }
            _ => {
                walk.pop();
            }
        }
    }
    Ok(PickleShape {
        depth: depth[root as usize],
        values: values[root as usize],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalars_and_flat_containers() {
        // protocol 2: PROTO 2, EMPTY_LIST, BININT1 1, BININT1 2, TUPLE2, APPEND, STOP
        let p = [0x80, 2, b']', b'K', 1, b'K', 2, 0x86, b'a', b'.'];
        assert_eq!(
            scan_pickle(&p),
            Ok(PickleShape {
                depth: 3,
                values: 4
            })
        );
        assert_eq!(
            scan_pickle(b"N."),
            Ok(PickleShape {
                depth: 1,
                values: 1
            })
        );
    }

    #[test]
    fn nesting_by_marks_is_measured() {
        let mut p = vec![b'('; 1000];
        p.extend(std::iter::repeat_n(b'l', 1000));
        p.push(b'.');
        let shape = scan_pickle(&p).unwrap();
        assert_eq!(shape.depth, 1000);
        assert_eq!(shape.values, 1000);
    }

    #[test]
    fn memo_references_count_at_each_use() {
        // x = []; then 20 times: x = [x, x] through BINPUT/BINGET.
        let mut p = vec![b']', b'q', 0];
        for i in 0..20_u8 {
            p.extend([b'0', b'(', b'h', i, b'h', i, b'l', b'q', i + 1]);
        }
        p.push(b'.');
        let shape = scan_pickle(&p).unwrap();
        assert_eq!(shape.depth, 21);
        assert_eq!(shape.values, (1 << 21) - 1);
    }

    #[test]
    fn a_list_that_contains_itself_is_refused() {
        // EMPTY_LIST, BINPUT 0, BINGET 0, APPEND, STOP
        let p = [b']', b'q', 0, b'h', 0, b'a', b'.'];
        assert!(scan_pickle(&p).unwrap_err().contains("contains itself"));
        // DUP copies: appending the copy is not a cycle.
        assert!(scan_pickle(b"]2a.").is_ok());
    }

    #[test]
    fn broken_streams_name_the_byte() {
        assert!(scan_pickle(b"]").unwrap_err().contains("no STOP"));
        assert!(scan_pickle(b"a.").unwrap_err().contains("underflow"));
        assert!(scan_pickle(b"h\x05.").unwrap_err().contains("memo entry 5"));
        assert!(
            scan_pickle(b"X\xff\xff\xff\x00abc.")
                .unwrap_err()
                .contains("past the end")
        );
        assert!(scan_pickle(b"\x97.").unwrap_err().contains("0x97"));
    }
}
