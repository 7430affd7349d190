//! The convolution as one node of burn's autodiff graph on flex: the forward of
//! [`super::conv_kernels::forward`], whose backward is [`super::conv_kernels::backward`].

use burn::backend::Flex;
use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::NoCheckpointing;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::tensor::FloatTensor;

use super::Activation;
use super::conv_geometry::ConvGeometry;
use super::conv_kernels;

/// The backward step; its state is the forward's input and weight (shared, not copied).
#[derive(Debug)]
struct ConvBackward;

/// What the backward step needs from the forward.
#[derive(Clone, Debug)]
struct ConvState {
    x: FlexTensor,
    weight: FlexTensor,
    /// The output, for a convolution with a ReLU fused in (shared, not copied).
    relu_out: Option<FlexTensor>,
    geometry: ConvGeometry,
}

impl Backward<Flex, 3> for ConvBackward {
    type State = ConvState;

    fn backward(self, ops: Ops<ConvState, 3>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [node_x, node_w, node_b] = ops.parents;
        let dy = grads.consume::<Flex>(&ops.node);
        let s = ops.state;
        let g = conv_kernels::backward(
            &s.x,
            &s.weight,
            &dy,
            s.relu_out.as_ref(),
            s.geometry,
            node_x.is_some(),
        );
        if let (Some(node), Some(dx)) = (node_x, g.x) {
            grads.register::<Flex>(node.id, dx);
        }
        if let Some(node) = node_w {
            grads.register::<Flex>(node.id, g.weight);
        }
        if let Some(node) = node_b {
            grads.register::<Flex>(node.id, g.bias);
        }
    }
}

/// The convolution (followed by `act`) on channels-last autodiff-flex tensors,
/// recorded for backward when any input is tracked.
pub(super) fn conv2d(
    x: FloatTensor<burn::backend::Autodiff<Flex>>,
    weight: FloatTensor<burn::backend::Autodiff<Flex>>,
    bias: FloatTensor<burn::backend::Autodiff<Flex>>,
    geometry: ConvGeometry,
    act: Activation,
) -> FloatTensor<burn::backend::Autodiff<Flex>> {
    let y = conv_kernels::forward(
        x.primitive(),
        weight.primitive(),
        bias.primitive(),
        geometry,
        act,
    );
    match ConvBackward
        .prepare::<NoCheckpointing>([x.node(), weight.node(), bias.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => {
            let state = ConvState {
                x: x.primitive().clone(),
                weight: weight.primitive().clone(),
                relu_out: (act == Activation::Relu).then(|| y.clone()),
                geometry,
            };
            prep.finish(state, y)
        }
        OpsKind::UnTracked(prep) => prep.finish(y),
    }
}
