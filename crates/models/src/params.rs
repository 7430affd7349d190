//! Reading a model's parameters back, for bit-for-bit comparisons of two models (seeding,
//! checkpoint round trips, resumed runs).

use burn::module::{ModuleVisitor, Param};
use burn::prelude::*;

struct Bits(Vec<u32>);

impl ModuleVisitor for Bits {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        let v = p
            .val()
            .into_data()
            .try_to_vec::<f32>()
            .expect("avn models hold f32 parameters");
        self.0.extend(v.iter().map(|x| x.to_bits()));
    }
}

/// The bits of every float parameter of `module`, in the module's visiting order (the same
/// for two modules of one type). Equal vectors mean bit-identical weights; parameter ids,
/// which are random, are not part of it.
pub fn parameter_bits<M: Module>(module: &M) -> Vec<u32> {
    let mut bits = Bits(Vec::new());
    module.visit(&mut bits);
    bits.0
}
