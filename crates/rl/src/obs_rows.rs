//! [`ObsRows`], the one host buffer of observation rows that rollouts, PPO's minibatches,
//! evaluation, single-environment agents and the benches all use, laid out by the schema of
//! [`crate::obs`] (its [`ObsField`]s and their sizes). Writing, slicing, gathering and moving
//! rows are written here once, for every field.

use std::ops::Range;

use crate::Result;
use crate::input::PolicyInput;
use crate::obs::{HostRows, ObsField, ObsLayout};

/// `rows` observations laid out by an [`ObsLayout`], one contiguous buffer per field (row `k`
/// of a field is `[k · len, (k + 1) · len)`), so that consecutive rows are what
/// [`ObsLayout::batch`] takes.
#[derive(Clone, Debug)]
pub struct ObsRows {
    layout: ObsLayout,
    rows: usize,
    data: [Vec<f32>; ObsField::COUNT],
}

impl ObsRows {
    /// `rows` zero observations.
    pub fn new(layout: ObsLayout, rows: usize) -> Self {
        Self {
            layout,
            rows,
            data: ObsField::ALL.map(|f| vec![0.0; rows * layout.field_len(f)]),
        }
    }

    /// The rows of `observations`, in order.
    ///
    /// # Errors
    /// An observation that does not fit `layout` (see [`ObsLayout::write_field`]).
    pub fn from_observations<'a, O: PolicyInput + 'a>(
        layout: ObsLayout,
        observations: impl ExactSizeIterator<Item = &'a O>,
    ) -> Result<Self> {
        let mut out = Self::new(layout, observations.len());
        for (row, obs) in observations.enumerate() {
            out.write(row, obs)?;
        }
        Ok(out)
    }

    /// The layout.
    pub fn layout(&self) -> ObsLayout {
        self.layout
    }

    /// Rows held.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Every row's values of `field`, `rows · field_len(field)`.
    pub fn field(&self, field: ObsField) -> &[f32] {
        &self.data[field as usize]
    }

    /// Writes `obs` into row `row`.
    ///
    /// # Errors
    /// An observation that does not fit the layout.
    ///
    /// # Panics
    /// If `row` is out of range.
    pub fn write<O: PolicyInput + ?Sized>(&mut self, row: usize, obs: &O) -> Result<()> {
        for f in ObsField::ALL {
            let l = self.layout.field_len(f);
            let slot = &mut self.data[f as usize][row * l..(row + 1) * l];
            self.layout.write_field(f, obs, slot)?;
        }
        Ok(())
    }

    /// Rows `range`, every field.
    ///
    /// # Panics
    /// If `range` is out of bounds.
    pub fn host(&self, range: Range<usize>) -> HostRows<'_> {
        let part = |f: ObsField| {
            let l = self.layout.field_len(f);
            &self.data[f as usize][range.start * l..range.end * l]
        };
        HostRows::new(range.len(), ObsField::ALL.map(part))
    }

    /// Every row, every field.
    pub fn all(&self) -> HostRows<'_> {
        self.host(0..self.rows)
    }

    /// A buffer of the rows `picked` of this one, in that order (a PPO minibatch).
    ///
    /// # Panics
    /// If a row is out of range.
    pub fn gather(&self, picked: &[usize]) -> Self {
        let data = ObsField::ALL.map(|f| {
            let l = self.layout.field_len(f);
            let src = &self.data[f as usize];
            let mut v = Vec::with_capacity(picked.len() * l);
            for &k in picked {
                v.extend_from_slice(&src[k * l..(k + 1) * l]);
            }
            v
        });
        Self {
            layout: self.layout,
            rows: picked.len(),
            data,
        }
    }

    /// Copies rows `from` onto the rows starting at `to` (a rollout's last slot to its first).
    ///
    /// # Panics
    /// If either range is out of bounds.
    pub fn copy_within(&mut self, from: Range<usize>, to: usize) {
        for f in ObsField::ALL {
            let l = self.layout.field_len(f);
            self.data[f as usize].copy_within(from.start * l..from.end * l, to * l);
        }
    }
}

#[cfg(test)]
mod tests {
    use avn_models::Visual;

    use super::*;
    use crate::MapLayout;

    fn layout() -> ObsLayout {
        ObsLayout {
            visual: Visual::Depth,
            image_size: 2,
            spectrogram: [1, 2],
            pointgoal: true,
            extra_views: true,
            maps: Some(MapLayout {
                geometric: 1,
                acoustic: 1,
                actions: 2,
            }),
        }
    }

    /// Rows whose every value is its row index, field by field.
    fn numbered(rows: usize) -> ObsRows {
        let mut r = ObsRows::new(layout(), rows);
        for f in ObsField::ALL {
            let l = r.layout.field_len(f);
            for (i, v) in r.data[f as usize].iter_mut().enumerate() {
                *v = (i / l) as f32;
            }
        }
        r
    }

    #[test]
    fn fields_have_the_layouts_sizes() {
        let r = ObsRows::new(layout(), 3);
        let lens: Vec<usize> = ObsField::ALL.map(|f| r.field(f).len() / 3).to_vec();
        assert_eq!(lens, [4, 4, 2, 5, 4]);
        assert_eq!(layout().row_len(), 19);
    }

    #[test]
    fn gather_host_and_copy_move_whole_rows_of_every_field() {
        let r = numbered(4);
        let g = r.gather(&[3, 1]);
        for f in ObsField::ALL {
            let l = layout().field_len(f);
            let want: Vec<f32> = [3.0, 1.0]
                .iter()
                .flat_map(|&k| std::iter::repeat_n(k, l))
                .collect();
            assert_eq!(g.field(f), want, "{f:?}");
        }
        let h = r.host(1..3);
        assert_eq!(h.rows(), 2);
        assert_eq!(
            h.field(ObsField::Spectrogram),
            [1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0]
        );
        assert_eq!(h.field(ObsField::PointGoal), [1.0, 1.0, 2.0, 2.0]);
        assert_eq!(h.field(ObsField::ExtraView).len(), 8);
        let mut c = numbered(4);
        c.copy_within(3..4, 0);
        for f in ObsField::ALL {
            let l = layout().field_len(f);
            assert!(c.field(f)[..l].iter().all(|&v| v == 3.0), "{f:?}");
            assert!(c.field(f)[l..2 * l].iter().all(|&v| v == 1.0), "{f:?}");
        }
    }
}
