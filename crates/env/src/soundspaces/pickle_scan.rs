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

/// The most values a decoded pickle may expand to (memo references counted at each use), and
/// the most values its decoding may copy on the way (see [`PickleShape::copied`]). A networkx
/// graph takes about 17 values per node (its `point` tuple, its adjacency entries), so this
/// admits graphs of ~60 000 nodes, far above Matterport3D's (a few thousand), and keeps
/// serde-pickle's decoding to a few hundred MiB (the fuzzer saw 3 GiB of resident memory with
/// a bound of 4 M on the expansion, and 4 GiB from a 4 KB file of repeated DUPs before copies
/// were bounded).
pub const MAX_PICKLE_VALUES: u64 = 1_000_000;

/// Bytes of string or byte payload that count as one more value: a `serde_pickle::Value` is
/// 32 bytes, so a value count bounds memory only if long strings weigh by their length.
const PAYLOAD_BYTES_PER_VALUE: u64 = 32;

/// What the scan measured: the decoded value's nesting depth (a scalar is 1), its number of
/// values with memo references expanded, and the values copied while the stream was decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PickleShape {
    /// Longest chain of containers from the root to a leaf, the leaf included.
    pub depth: u32,
    /// Values in the decoded tree, saturating at `u64::MAX`; a string or bytes value counts
    /// one more per 32 bytes of payload.
    pub values: u64,
    /// Values `serde-pickle` copies before the tree is built: `DUP` copies the top of the
    /// stack, and memoising a memo reference or resolving one for `REDUCE`/`STACK_GLOBAL`
    /// copies the memo's value (its memo references stay references). The copies need not end
    /// up in the result (they can stay on the stack), so [`PickleShape::values`] misses them.
    pub copied: u64,
}

/// Why a pickle was not scanned to its end.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PickleScanError {
    /// The opcode stream cannot be followed; decoding would fail too.
    #[error("byte {at}: {what}")]
    Malformed {
        /// Byte offset just past the opcode that could not be followed.
        at: usize,
        /// What went wrong there.
        what: String,
    },
    /// Decoding would copy more than `limit` values (the scan stops there, so that scanning
    /// itself stays bounded).
    #[error(
        "decoding copies more than {limit} values by byte {at} (DUP or memo references \
         copied over and over)"
    )]
    TooManyCopies {
        /// Byte offset where the copy budget ran out.
        at: usize,
        /// The budget, [`MAX_PICKLE_VALUES`].
        limit: u64,
    },
}

/// A value on the stack or inside a container: its node, and whether it is held through a
/// memo reference (serde-pickle's `Value::MemoRef`, which stays one value until the end).
#[derive(Clone, Copy, Debug)]
struct Item {
    node: u32,
    by_ref: bool,
}

/// A node of the shape graph: the values directly inside one value, and its size as
/// serde-pickle holds it during decoding (memo references inside count one each).
#[derive(Clone, Debug)]
struct Node {
    children: Vec<Item>,
    /// This value's own weight: 1, plus its payload for a string or bytes value.
    own: u64,
    shallow: u64,
}

/// The scanner's state: the shape graph, the stack (`None` is a MARK), the memo and the
/// values copied so far.
struct Scan<'a> {
    bytes: &'a [u8],
    pos: usize,
    nodes: Vec<Node>,
    stack: Vec<Option<Item>>,
    memo: HashMap<u64, u32>,
    copied: u64,
}

type Step<T> = Result<T, PickleScanError>;

/// Replays `bytes`' opcodes and returns the shape of the value they decode to.
///
/// # Errors
/// [`PickleScanError::Malformed`] naming the byte offset where the stream cannot be followed,
/// or saying that the structure contains itself (decoding refuses recursive structures too);
/// [`PickleScanError::TooManyCopies`] when decoding would copy more than
/// [`MAX_PICKLE_VALUES`] values.
pub fn scan_pickle(bytes: &[u8]) -> Result<PickleShape, PickleScanError> {
    let mut scan = Scan {
        bytes,
        pos: 0,
        nodes: Vec::new(),
        stack: Vec::new(),
        memo: HashMap::new(),
        copied: 0,
    };
    let root = scan.run()?;
    let (depth, values) =
        shape_of(&scan.nodes, root.node).map_err(|what| PickleScanError::Malformed {
            at: scan.pos,
            what: what.into(),
        })?;
    Ok(PickleShape {
        depth,
        values,
        copied: scan.copied,
    })
}

impl Scan<'_> {
    fn fail<T>(&self, what: &str) -> Step<T> {
        Err(PickleScanError::Malformed {
            at: self.pos,
            what: what.into(),
        })
    }

    fn take(&mut self, n: u64) -> Step<&[u8]> {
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

    fn le(&mut self, n: u64) -> Step<u64> {
        Ok(self
            .take(n)?
            .iter()
            .rev()
            .fold(0_u64, |acc, &b| (acc << 8) | u64::from(b)))
    }

    fn line(&mut self) -> Step<&[u8]> {
        let rest = &self.bytes[self.pos..];
        let Some(end) = rest.iter().position(|&b| b == b'\n') else {
            return self.fail("line argument without a newline");
        };
        self.pos += end + 1;
        Ok(&rest[..end])
    }

    /// A length-prefixed argument: `n` bytes of little-endian length, then the data; returns
    /// the data's length. A 4-byte length is signed where `signed` (BINSTRING, LONG4).
    fn counted(&mut self, n: u64, signed: bool) -> Step<u64> {
        let len = self.le(n)?;
        if signed && len >= 1 << 31 {
            return self.fail("negative length");
        }
        self.take(len).map(|_| len)
    }

    /// What `item` adds to the size of a container holding it.
    fn cost(&self, item: Item) -> u64 {
        if item.by_ref {
            1
        } else {
            self.nodes[item.node as usize].shallow
        }
    }

    fn push_node(&mut self, children: Vec<Item>, own: u64) {
        let shallow = children
            .iter()
            .fold(own, |acc, &c| acc.saturating_add(self.cost(c)));
        self.nodes.push(Node {
            children,
            own,
            shallow,
        });
        let node = (self.nodes.len() - 1) as u32;
        self.stack.push(Some(Item {
            node,
            by_ref: false,
        }));
    }

    fn push_new(&mut self, children: Vec<Item>) {
        self.push_node(children, 1);
    }

    /// A string, bytes or number whose argument was `payload` bytes long.
    fn push_scalar(&mut self, payload: u64) {
        self.push_node(Vec::new(), 1 + payload / PAYLOAD_BYTES_PER_VALUE);
    }

    /// Charges a copy of `node`'s value (memo references inside stay references).
    fn charge_copy(&mut self, node: u32) -> Step<()> {
        self.copied = self
            .copied
            .saturating_add(self.nodes[node as usize].shallow);
        if self.copied > MAX_PICKLE_VALUES {
            return Err(PickleScanError::TooManyCopies {
                at: self.pos,
                limit: MAX_PICKLE_VALUES,
            });
        }
        Ok(())
    }

    /// A new node holding a copy of `node`'s value, charged.
    fn copy(&mut self, node: u32) -> Step<u32> {
        self.charge_copy(node)?;
        let copy = self.nodes[node as usize].clone();
        self.nodes.push(copy);
        Ok((self.nodes.len() - 1) as u32)
    }

    fn pop(&mut self) -> Step<Item> {
        match self.stack.pop() {
            Some(Some(item)) => Ok(item),
            Some(None) => self.fail("a MARK where a value was expected"),
            None => self.fail("stack underflow"),
        }
    }

    /// Pops a value and, where it is a memo reference, resolves it: serde-pickle copies the
    /// memo's value.
    fn pop_resolve(&mut self) -> Step<Item> {
        let item = self.pop()?;
        if item.by_ref {
            self.charge_copy(item.node)?;
        }
        Ok(Item {
            node: item.node,
            by_ref: false,
        })
    }

    fn pop_mark(&mut self) -> Step<Vec<Item>> {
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

    fn top(&self) -> Step<Item> {
        match self.stack.last() {
            Some(Some(item)) => Ok(*item),
            _ => self.fail("no value on top of the stack"),
        }
    }

    /// Adds `items` to the container on top of the stack (the memo's value where the top is a
    /// reference to it).
    fn extend_top(&mut self, items: Vec<Item>) -> Step<()> {
        let top = self.top()?.node as usize;
        let added = items
            .iter()
            .fold(0_u64, |acc, &c| acc.saturating_add(self.cost(c)));
        let node = &mut self.nodes[top];
        node.shallow = node.shallow.saturating_add(added);
        node.children.extend(items);
        Ok(())
    }

    /// PUT: the top moves into the memo and a reference to it takes its place; a reference on
    /// top is copied into the new entry.
    fn memo_put(&mut self, id: u64) -> Step<()> {
        let top = self.top()?;
        let node = if top.by_ref {
            self.copy(top.node)?
        } else {
            top.node
        };
        self.memo.insert(id, node);
        self.stack.pop();
        self.stack.push(Some(Item { node, by_ref: true }));
        Ok(())
    }

    fn memo_get(&mut self, id: u64) -> Step<()> {
        match self.memo.get(&id) {
            Some(&node) => {
                self.stack.push(Some(Item { node, by_ref: true }));
                Ok(())
            }
            None => self.fail(&format!("memo entry {id} is missing")),
        }
    }

    /// The memo index of a PUT/GET opcode: a decimal line (`p`, `g`), one byte (`q`, `h`),
    /// four little-endian bytes (`r`, `j`), or the next free index (MEMOIZE).
    fn memo_index(&mut self, op: u8) -> Step<u64> {
        match op {
            b'p' | b'g' => self.decimal_line(),
            b'q' | b'h' => self.le(1),
            b'r' | b'j' => self.le(4),
            _ => Ok(self.memo.len() as u64),
        }
    }

    fn decimal_line(&mut self) -> Step<u64> {
        let line = self.line()?;
        match std::str::from_utf8(line)
            .ok()
            .and_then(|s| s.trim().parse().ok())
        {
            Some(id) => Ok(id),
            None => self.fail("memo index is not a decimal number"),
        }
    }

    /// Replays opcodes up to STOP; returns the root.
    fn run(&mut self) -> Step<Item> {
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
                // DUP: serde-pickle pushes a copy of the top (of the memo's value where the
                // top is a reference).
                b'2' => {
                    let top = self.top()?;
                    let node = self.copy(top.node)?;
                    self.stack.push(Some(Item {
                        node,
                        by_ref: false,
                    }));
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
                b'N' | 0x88 | 0x89 => self.push_scalar(0),
                b'I' | b'L' | b'F' | b'S' | b'V' => {
                    let len = self.line()?.len() as u64;
                    self.push_scalar(len);
                }
                b'G' => {
                    self.take(8)?;
                    self.push_scalar(0);
                }
                b'J' => {
                    self.take(4)?;
                    self.push_scalar(0);
                }
                b'K' => {
                    self.take(1)?;
                    self.push_scalar(0);
                }
                b'M' => {
                    self.take(2)?;
                    self.push_scalar(0);
                }
                0x8a | b'C' | b'U' | 0x8c => {
                    let len = self.counted(1, false)?;
                    self.push_scalar(len);
                }
                0x8b | b'T' => {
                    let len = self.counted(4, true)?;
                    self.push_scalar(len);
                }
                b'B' | b'X' => {
                    let len = self.counted(4, false)?;
                    self.push_scalar(len);
                }
                0x8d | 0x8e | 0x96 => {
                    let len = self.counted(8, false)?;
                    self.push_scalar(len);
                }
                b'c' => {
                    let len = self.line()?.len() + self.line()?.len();
                    self.push_scalar(len as u64);
                }
                // Containers built from the stack.
                b')' | b']' | b'}' | 0x8f => self.push_new(Vec::new()),
                0x85..=0x87 => {
                    let n = usize::from(op - 0x84);
                    let mut items = (0..n).map(|_| self.pop()).collect::<Step<Vec<_>>>()?;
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
                // Objects: their parts become children (an over-estimate of what decoding
                // keeps). STACK_GLOBAL and REDUCE resolve (copy) memo references first.
                0x93 | b'R' => {
                    let b = self.pop_resolve()?;
                    let a = self.pop_resolve()?;
                    self.push_new(vec![a, b]);
                }
                0x81 => {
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
fn shape_of(nodes: &[Node], root: u32) -> Result<(u32, u64), &'static str> {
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
                for c in &nodes[vi].children {
                    match state[c.node as usize] {
                        OPEN => return Err("the structure contains itself"),
                        UNSEEN => walk.push(c.node),
                        _ => {}
                    }
                }
            }
            OPEN => {
                walk.pop();
                let node = &nodes[vi];
                depth[vi] = 1 + node
                    .children
                    .iter()
                    .map(|c| depth[c.node as usize])
                    .max()
                    .unwrap_or(0);
                values[vi] = node.children.iter().fold(node.own, |acc, c| {
                    acc.saturating_add(values[c.node as usize])
                });
                state[vi] = DONE;
            }
            _ => {
                walk.pop();
            }
        }
    }
    Ok((depth[root as usize], values[root as usize]))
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
                values: 4,
                copied: 0
            })
        );
        assert_eq!(
            scan_pickle(b"N."),
            Ok(PickleShape {
                depth: 1,
                values: 1,
                copied: 0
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
        let e = scan_pickle(&p).unwrap_err().to_string();
        assert!(e.contains("contains itself"), "{e}");
        // DUP copies: appending the copy is not a cycle.
        assert!(scan_pickle(b"]2a.").is_ok());
    }

    #[test]
    fn broken_streams_name_the_byte() {
        let e = |p: &[u8]| scan_pickle(p).unwrap_err().to_string();
        assert!(e(b"]").contains("no STOP"));
        assert!(e(b"a.").contains("underflow"));
        assert!(e(b"h\x05.").contains("memo entry 5"));
        assert!(e(b"X\xff\xff\xff\x00abc.").contains("past the end"));
        assert!(e(b"\x97.").contains("0x97"));
        assert!(e(b"2.").contains("byte 1"));
    }

    /// A list of `n` small integers: `] ( K0 K0 … e`.
    fn list_of(n: usize) -> Vec<u8> {
        let mut p = vec![b']', b'('];
        for _ in 0..n {
            p.extend([b'K', 0]);
        }
        p.push(b'e');
        p
    }

    #[test]
    fn dup_copies_are_counted_though_they_stay_on_the_stack() {
        // The root is the last copy; the other 9 copies stay on the stack, as in the fuzz
        // finding that held 4 GiB for a 4 KB file.
        let mut p = list_of(99);
        p.extend([b'2'; 10]);
        p.push(b'.');
        let shape = scan_pickle(&p).unwrap();
        assert_eq!(shape.values, 100);
        assert_eq!(shape.copied, 10 * 100);
        let mut p = list_of(999);
        p.extend(std::iter::repeat_n(b'2', 1001));
        p.push(b'.');
        assert_eq!(
            scan_pickle(&p),
            Err(PickleScanError::TooManyCopies {
                at: p.len() - 1,
                limit: MAX_PICKLE_VALUES
            })
        );
    }

    #[test]
    fn memoising_or_resolving_a_reference_copies_the_value_but_not_its_references() {
        // x = list of 99; memo 0 = x; memo 1 = copy of x (PUT of a reference).
        let mut p = list_of(99);
        p.extend([b'q', 0, b'q', 1]);
        // A list holding both references: references inside a copy are not copied again.
        p.extend([
            b']', b'q', 2, b'h', 0, b'a', b'h', 1, b'a', b'h', 2, b'q', 3, b'.',
        ]);
        let shape = scan_pickle(&p).unwrap();
        assert_eq!(shape.copied, 100 + 3);
        assert_eq!(shape.values, 201);
        // REDUCE resolves both of its arguments: GET 0 (a 100-value list), GET 1.
        let mut p = list_of(99);
        p.extend([b'q', 0, b'h', 0, b'R', b'.']);
        assert_eq!(scan_pickle(&p).unwrap().copied, 2 * 100);
    }

    #[test]
    fn long_strings_weigh_by_their_length() {
        let mut p = vec![b'X'];
        p.extend(3200_u32.to_le_bytes());
        p.extend([b'a'; 3200]);
        p.extend([b'2', b'.']);
        let shape = scan_pickle(&p).unwrap();
        assert_eq!(shape.values, 101);
        assert_eq!(shape.copied, 101);
    }
}
