//! Vehicle files through Bevy's asset system: a loader for their text, the catalogue `Tab`
//! cycles through, and hot reload that keeps the last good vehicle when an edit is invalid.

use std::path::PathBuf;
use std::sync::Arc;

use bevy::asset::io::{AssetSourceBuilder, AssetSourceId, Reader};
use bevy::asset::{AssetLoadFailedEvent, AssetLoader, AssetPath, LoadContext};
use bevy::prelude::*;
use bevy_hydrodynamics::files::vehicle_from_str;
use bevy_hydrodynamics::model::VehicleModel;

use crate::options::StartPlan;

/// The asset source the vehicle files are read from (the plan's vehicle folder).
pub const VEHICLE_SOURCE: &str = "vehicles";

/// The text of a vehicle file, as read; it is parsed and checked by [`apply_vehicle_files`], so
/// an invalid file is reported in the HUD instead of failing the load.
#[derive(Asset, TypePath, Debug)]
pub struct VehicleText(pub String);

/// Reads `.ron` files of the vehicle source as text.
#[derive(Default, TypePath)]
pub struct VehicleTextLoader;

/// Why a vehicle file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum VehicleTextError {
    /// The file could not be read.
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    /// The file is not UTF-8 text.
    #[error("the file is not UTF-8 text: {0}")]
    Utf8(#[from] std::string::FromUtf8Error),
}

impl AssetLoader for VehicleTextLoader {
    type Asset = VehicleText;
    type Settings = ();
    type Error = VehicleTextError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        _load_context: &mut LoadContext<'_>,
    ) -> Result<VehicleText, VehicleTextError> {
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await?;
        Ok(VehicleText(String::from_utf8(bytes)?))
    }

    fn extensions(&self) -> &[&str] {
        &["ron"]
    }
}

/// Why the vehicle changed (how the next one is placed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VehicleChange {
    /// A vehicle chosen (start, `Tab`): placed at the start.
    Chosen,
    /// The same file edited: the new vehicle carries on from the old one's pose and velocity.
    Reloaded,
}

/// The vehicle being flown: the last good model of the chosen file, and the error of the
/// latest edit if it was invalid.
#[derive(Resource, Default)]
pub struct CurrentVehicle {
    /// Index into the plan's `vehicle_files`.
    pub index: usize,
    /// The last good model of that file (none until one loads).
    pub model: Option<Arc<VehicleModel>>,
    /// What was wrong with the file's latest version, shown in the HUD.
    pub error: Option<String>,
    /// Counts every new model, so the simulation knows when to respawn.
    pub generation: u64,
    /// Why the model last changed.
    pub change: Option<VehicleChange>,
    handle: Handle<VehicleText>,
}

impl CurrentVehicle {
    /// The chosen file's path on disk.
    pub fn path(&self, plan: &StartPlan) -> PathBuf {
        plan.vehicle_dir.join(
            plan.vehicle_files
                .get(self.index)
                .map_or("", |s| s.as_str()),
        )
    }
}

/// Asks for the next vehicle of the catalogue (what `Tab` sends).
#[derive(Message, Clone, Copy, Debug, Default)]
pub struct NextVehicle;

/// Registers the `vehicles://` source; must run before `AssetPlugin` is added.
pub fn register_vehicle_source(app: &mut App, plan: &StartPlan) {
    let dir = plan.vehicle_dir.to_string_lossy().into_owned();
    app.register_asset_source(
        VEHICLE_SOURCE,
        AssetSourceBuilder::platform_default(&dir, None),
    );
}

/// The loader, the catalogue and hot reload (needs `AssetPlugin`).
pub struct VehicleFilesPlugin;

impl Plugin for VehicleFilesPlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<VehicleText>()
            .init_asset_loader::<VehicleTextLoader>()
            .init_resource::<CurrentVehicle>()
            .add_message::<NextVehicle>()
            .add_systems(Startup, load_first_vehicle)
            .add_systems(
                PreUpdate,
                (
                    choose_next_vehicle,
                    apply_vehicle_files,
                    report_failed_loads,
                )
                    .chain(),
            );
    }
}

fn asset_path(file: &str) -> AssetPath<'static> {
    AssetPath::from(file.to_string()).with_source(AssetSourceId::from(VEHICLE_SOURCE))
}

fn load_first_vehicle(
    plan: Res<StartPlan>,
    server: Res<AssetServer>,
    mut current: ResMut<CurrentVehicle>,
) {
    current.index = plan.first_vehicle;
    if let Some(file) = plan.vehicle_files.get(current.index) {
        current.handle = server.load(asset_path(file));
    }
}

fn choose_next_vehicle(
    mut next: MessageReader<NextVehicle>,
    plan: Res<StartPlan>,
    server: Res<AssetServer>,
    texts: Res<Assets<VehicleText>>,
    mut current: ResMut<CurrentVehicle>,
) {
    if next.read().count() == 0 || plan.vehicle_files.len() < 2 {
        return;
    }
    current.index = (current.index + 1) % plan.vehicle_files.len();
    current.handle = server.load(asset_path(&plan.vehicle_files[current.index]));
    current.model = None;
    current.error = None;
    // an already loaded file sends no new event: parse it now
    if let Some(text) = texts.get(&current.handle) {
        let text = text.0.clone();
        parse_into(&mut current, &plan, &text, VehicleChange::Chosen);
    }
}

fn parse_into(current: &mut CurrentVehicle, plan: &StartPlan, text: &str, change: VehicleChange) {
    let overrides: &[String] = if current.index == plan.first_vehicle {
        &plan.overrides
    } else {
        &[]
    };
    match vehicle_from_str(&current.path(plan), text, overrides) {
        Ok(model) => {
            let change = if current.model.is_none() {
                VehicleChange::Chosen
            } else {
                change
            };
            current.model = Some(Arc::new(model));
            current.error = None;
            current.generation += 1;
            current.change = Some(change);
            info!("vehicle {}: loaded", current.path(plan).display());
        }
        Err(e) => {
            warn!("{e}");
            current.error = Some(e.to_string());
        }
    }
}

/// Parses the chosen file whenever it is (re)loaded.
pub fn apply_vehicle_files(
    mut events: MessageReader<AssetEvent<VehicleText>>,
    plan: Res<StartPlan>,
    texts: Res<Assets<VehicleText>>,
    mut current: ResMut<CurrentVehicle>,
) {
    let id = current.handle.id();
    let mut changed = None;
    for event in events.read() {
        match event {
            AssetEvent::Added { id: e } if *e == id => changed = Some(VehicleChange::Chosen),
            AssetEvent::Modified { id: e } if *e == id => changed = Some(VehicleChange::Reloaded),
            _ => {}
        }
    }
    let (Some(change), Some(text)) = (changed, texts.get(id)) else {
        return;
    };
    let text = text.0.clone();
    parse_into(&mut current, &plan, &text, change);
}

fn report_failed_loads(
    mut failed: MessageReader<AssetLoadFailedEvent<VehicleText>>,
    mut current: ResMut<CurrentVehicle>,
    plan: Res<StartPlan>,
) {
    for event in failed.read() {
        if event.id == current.handle.id() {
            current.error = Some(format!(
                "{}: {}",
                current.path(&plan).display(),
                event.error
            ));
        }
    }
}
