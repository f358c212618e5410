//! An ONNX policy loaded with tract (pure Rust): its graph optimised for one observation at a
//! time, its contract read from the file's metadata.

use std::path::{Path, PathBuf};

use tract_onnx::pb;
use tract_onnx::prelude::*;

use super::contract::{CONTRACT_KEY, Contract, Misfit};
use crate::tasks::TaskKind;

/// Why a policy file cannot be used: the file, the contract's field where one is at fault, and
/// what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {}{message}", path.display(), self.at())]
pub struct PolicyError {
    /// The ONNX file.
    pub path: PathBuf,
    /// The contract's field (`action.channels[0]`), or with `in_scenario` the scenario's
    /// (`sensors.depth`, `dt`), at fault; none for the file or its graph.
    pub field: Option<String>,
    /// Whether `field` is the scenario's.
    pub in_scenario: bool,
    /// What is wrong.
    pub message: String,
}

impl PolicyError {
    fn of_file(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            field: None,
            in_scenario: false,
            message: message.into(),
        }
    }

    /// A contract's misfit, in the file at `path`.
    pub fn misfit(path: &Path, m: Misfit) -> Self {
        Self {
            path: path.to_path_buf(),
            field: (!m.field.is_empty()).then_some(m.field),
            in_scenario: m.in_scenario,
            message: m.message,
        }
    }

    /// Where it is, before the message: the contract's field, or the scenario's.
    fn at(&self) -> String {
        match (&self.field, self.in_scenario) {
            (Some(f), false) => format!("`{f}`: "),
            (Some(f), true) => format!("the scenario's `{f}`: "),
            (None, _) => String::new(),
        }
    }
}

/// The runnable graph tract makes of a policy.
type Runnable = std::sync::Arc<TypedRunnableModel>;

/// A policy read from an ONNX file, ready to act (module docs). Cheap to share (`Arc`); acting
/// takes `&self`.
#[derive(Debug)]
pub struct OnnxPolicy {
    path: PathBuf,
    contract: Contract,
    task: TaskKind,
    model: Runnable,
}

impl OnnxPolicy {
    /// Loads `path`: the file read, its contract found and checked against its task, its graph
    /// checked to take one observation of the task's size and give one action value per
    /// channel, and optimised. A corrupt file, a missing contract, a graph of another size: an
    /// error naming the file (and the contract's field).
    pub fn load(path: &Path) -> Result<Self, PolicyError> {
        let bytes = std::fs::read(path)
            .map_err(|e| PolicyError::of_file(path, format!("cannot read it: {e}")))?;
        let onnx = tract_onnx::onnx();
        let proto = onnx
            .proto_model_for_read(&mut bytes.as_slice())
            .map_err(|e| PolicyError::of_file(path, format!("not an ONNX model ({e:#})")))?;
        let contract = contract_of(&proto).map_err(|m| PolicyError::misfit(path, m))?;
        let task = contract.task().map_err(|m| PolicyError::misfit(path, m))?;
        let (m, w) = (task.observation_len(), task.channels().len());
        check_graph(&proto, m).map_err(|e| PolicyError::of_file(path, e))?;
        let graph = |e: TractError| PolicyError::of_file(path, format!("its graph: {e:#}"));
        let model = onnx
            .model_for_proto_model(&proto)
            .and_then(|model| model.with_input_fact(0, f32::fact([1, m]).into()))
            .and_then(|model| model.into_optimized())
            .and_then(|model| model.into_runnable())
            .map_err(graph)?;
        let policy = Self {
            path: path.to_path_buf(),
            contract,
            task,
            model,
        };
        let given = policy.run(&vec![0.0; m]).map_err(graph)?.len();
        if given != w {
            return Err(PolicyError::of_file(
                path,
                format!(
                    "its graph gives {given} values for the {w} channels {:?}",
                    task.channels()
                ),
            ));
        }
        Ok(policy)
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// What it was trained on.
    pub fn contract(&self) -> &Contract {
        &self.contract
    }

    /// Its task.
    pub fn task(&self) -> TaskKind {
        self.task
    }

    /// The graph's output for one observation (the task's size), as it gives it.
    fn run(&self, observation: &[f32]) -> TractResult<Vec<f32>> {
        let input =
            tract_ndarray::Array2::from_shape_vec((1, observation.len()), observation.to_vec())?;
        let outputs = self.model.run(tvec!(Tensor::from(input).into()))?;
        let output = outputs
            .first()
            .ok_or_else(|| TractError::msg("the graph gives no output"))?;
        Ok(output
            .to_plain_array_view::<f32>()?
            .iter()
            .copied()
            .collect())
    }

    /// The action for `observation` (the task's size) into `action` (one value per channel),
    /// as the graph computes it (not clipped; the pilot clips it to [−1, 1]). An error from
    /// tract names the file.
    pub fn act(&self, observation: &[f32], action: &mut [f32]) -> Result<(), PolicyError> {
        let out = self
            .run(observation)
            .map_err(|e| PolicyError::of_file(&self.path, format!("inference: {e:#}")))?;
        if out.len() != action.len() {
            return Err(PolicyError::of_file(
                &self.path,
                format!("{} action values for {} channels", out.len(), action.len()),
            ));
        }
        action.copy_from_slice(&out);
        Ok(())
    }
}

/// The contract in a model's metadata.
fn contract_of(proto: &pb::ModelProto) -> Result<Contract, Misfit> {
    let entry = (proto.metadata_props.iter()).find(|p| p.key == CONTRACT_KEY);
    let Some(entry) = entry else {
        let keys: Vec<&str> = proto
            .metadata_props
            .iter()
            .map(|p| p.key.as_str())
            .collect();
        return Err(Misfit {
            field: String::new(),
            in_scenario: false,
            message: format!(
                "no `{CONTRACT_KEY}` in its metadata (it has {keys:?}): export it with bevy_hydro.onnx, which writes what it was trained on"
            ),
        });
    };
    Contract::from_json(&entry.value).map_err(|m| Misfit {
        message: format!("its contract: {}", m.message),
        ..m
    })
}

/// The graph takes one input whose last dimension, where it is given, is `m`.
fn check_graph(proto: &pb::ModelProto, m: usize) -> Result<(), String> {
    let graph = proto.graph.as_ref().ok_or("it holds no graph")?;
    let initializers: Vec<&str> = graph.initializer.iter().map(|t| t.name.as_str()).collect();
    let inputs: Vec<&pb::ValueInfoProto> = (graph.input.iter())
        .filter(|i| !initializers.contains(&i.name.as_str()))
        .collect();
    let [input] = inputs.as_slice() else {
        return Err(format!(
            "its graph takes {} inputs; a policy takes one, the observation",
            inputs.len()
        ));
    };
    let last = input
        .r#type
        .as_ref()
        .and_then(|t| match &t.value {
            Some(pb::type_proto::Value::TensorType(t)) => t.shape.as_ref()?.dim.last().cloned(),
            _ => None,
        })
        .and_then(|d| match d.value {
            Some(pb::tensor_shape_proto::dimension::Value::DimValue(v)) => Some(v),
            _ => None,
        });
    match last {
        Some(v) if v != m as i64 => Err(format!(
            "its input `{}` takes {v} values; the contract's observation has {m}",
            input.name
        )),
        _ => Ok(()),
    }
}
