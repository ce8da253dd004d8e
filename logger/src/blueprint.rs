//! The default layout of a recording's views ([`default_layout`], over the entity paths of
//! [`crate::layout`]) and a small blueprint writer: containers and views with their view
//! properties.
//!
//! `re_sdk`'s blueprint builder cannot set a view's properties (the legend of a plot, the
//! visible bounds of a 2D view, the eye of a 3D view), which the default layout needs to be
//! readable at the viewer's default window size. This writes the same blueprint archetypes
//! the Python SDK writes, into a blueprint store sent ahead of the data.

use re_sdk::external::re_log_types::{BlueprintActivationCommand, LogMsg, RecordingId};
use re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PanelBlueprint, TimePanelBlueprint, ViewBlueprint, ViewContents,
    ViewportBlueprint,
};
use re_sdk_types::blueprint::components::{
    ColumnShare, ContainerKind, GridColumns, IncludedContent, PanelState, PlayState,
    QueryExpression, RootContainer, RowShare, TimelineName, ViewClass,
};
use re_sdk_types::components::Name;
use re_sdk_types::datatypes::{Float32, UInt32};
use re_sdk_types::{AsComponents, SerializedComponentBatch};
use uuid::Uuid;

use re_sdk_types::blueprint::archetypes::{
    EyeControls3D, PlotLegend, VisibleTimeRanges, VisualBounds2D,
};
use re_sdk_types::blueprint::components::Eye3DKind;
use re_sdk_types::datatypes::{TimeRange, TimeRangeBoundary, VisibleTimeRange};

use crate::layout::{APP_ID, EVENTS, PARAMETERS, TIMELINE, ZOOM_IM, ZOOM_RE};
use crate::rr::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};

/// A container or a view.
pub enum Node {
    /// Children side by side, stacked, in a grid or in tabs.
    Container(Container),
    /// One view.
    View(View),
}

/// A container of nodes.
pub struct Container {
    kind: ContainerKind,
    name: Option<String>,
    children: Vec<Node>,
    shares: Option<Vec<f32>>,
    grid_columns: Option<u32>,
}

/// A view: its class, name, origin, contents and properties.
pub struct View {
    class: &'static str,
    name: String,
    origin: String,
    contents: Vec<String>,
    properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
}

impl Container {
    fn new(kind: ContainerKind, children: impl IntoIterator<Item = Node>) -> Container {
        Container {
            kind,
            name: None,
            children: children.into_iter().collect(),
            shares: None,
            grid_columns: None,
        }
    }
    /// Children side by side.
    pub fn horizontal(children: impl IntoIterator<Item = Node>) -> Container {
        Self::new(ContainerKind::Horizontal, children)
    }
    /// Children stacked.
    pub fn vertical(children: impl IntoIterator<Item = Node>) -> Container {
        Self::new(ContainerKind::Vertical, children)
    }
    /// Children in tabs (the first one shown).
    pub fn tabs(children: impl IntoIterator<Item = Node>) -> Container {
        Self::new(ContainerKind::Tabs, children)
    }
    /// Children in a grid of `columns` columns.
    pub fn grid(columns: u32, children: impl IntoIterator<Item = Node>) -> Container {
        Container {
            grid_columns: Some(columns),
            ..Self::new(ContainerKind::Grid, children)
        }
    }
    /// The name shown on its tab.
    pub fn named(mut self, name: &str) -> Container {
        self.name = Some(name.to_string());
        self
    }
    /// Relative sizes of the children (columns of a horizontal container, rows of a vertical).
    pub fn shares(mut self, shares: impl IntoIterator<Item = f32>) -> Container {
        self.shares = Some(shares.into_iter().collect());
        self
    }
}

impl View {
    fn new(class: &'static str, name: &str, origin: &str) -> View {
        View {
            class,
            name: name.to_string(),
            origin: origin.to_string(),
            contents: vec!["$origin/**".to_string()],
            properties: Vec::new(),
        }
    }
    /// A time series view.
    pub fn time_series(name: &str, origin: &str) -> View {
        Self::new("TimeSeries", name, origin)
    }
    /// A 2D spatial view.
    pub fn spatial_2d(name: &str, origin: &str) -> View {
        Self::new("2D", name, origin)
    }
    /// A 3D spatial view.
    pub fn spatial_3d(name: &str, origin: &str) -> View {
        Self::new("3D", name, origin)
    }
    /// A text log view.
    pub fn text_log(name: &str, origin: &str) -> View {
        Self::new("TextLog", name, origin)
    }
    /// A text document view.
    pub fn text_document(name: &str, origin: &str) -> View {
        Self::new("TextDocument", name, origin)
    }
    /// The entity queries (`+ $origin/**`, `- $origin/zoom_ticks`, …) instead of the subtree.
    pub fn contents(mut self, queries: impl IntoIterator<Item = impl Into<String>>) -> View {
        self.contents = queries.into_iter().map(Into::into).collect();
        self
    }
    /// A view property (`PlotLegend`, `VisualBounds2D`, `EyeControls3D`, …), stored under
    /// the archetype's name as the viewer expects.
    pub fn property(mut self, name: &'static str, archetype: &dyn AsComponents) -> View {
        self.properties
            .push((name, archetype.as_serialized_batches()));
        self
    }
}

impl From<Container> for Node {
    fn from(c: Container) -> Node {
        Node::Container(c)
    }
}

impl From<View> for Node {
    fn from(v: View) -> Node {
        Node::View(v)
    }
}

/// Logs `node` and its children; returns its blueprint path.
fn log_node(rec: &RecordingStream, node: &Node) -> RecordingStreamResult<String> {
    match node {
        Node::View(v) => log_view(rec, v),
        Node::Container(c) => log_container(rec, c),
    }
}

fn log_view(rec: &RecordingStream, v: &View) -> RecordingStreamResult<String> {
    let path = format!("view/{}", Uuid::new_v4());
    rec.log(
        format!("{path}/ViewContents"),
        &ViewContents::new(v.contents.iter().map(|q| QueryExpression(q.clone().into()))),
    )?;
    rec.log(
        path.as_str(),
        &ViewBlueprint::new(ViewClass(v.class.into()))
            .with_display_name(Name(v.name.clone().into()))
            .with_space_origin(v.origin.clone()),
    )?;
    for (name, batches) in &v.properties {
        rec.log_serialized_batches(format!("{path}/{name}"), false, batches.clone())?;
    }
    Ok(path)
}

fn log_container(rec: &RecordingStream, c: &Container) -> RecordingStreamResult<String> {
    log_container_with_id(rec, c, Uuid::new_v4())
}

fn log_container_with_id(
    rec: &RecordingStream,
    c: &Container,
    id: Uuid,
) -> RecordingStreamResult<String> {
    let children = c
        .children
        .iter()
        .map(|n| log_node(rec, n))
        .collect::<RecordingStreamResult<Vec<_>>>()?;
    let mut arch = ContainerBlueprint::new(c.kind)
        .with_contents(children.into_iter().map(|p| IncludedContent(p.into())));
    if let Some(name) = &c.name {
        arch = arch.with_display_name(Name(name.clone().into()));
    }
    if let Some(s) = &c.shares {
        arch = match c.kind {
            ContainerKind::Vertical => {
                arch.with_row_shares(s.iter().map(|&x| RowShare(Float32(x))))
            }
            _ => arch.with_col_shares(s.iter().map(|&x| ColumnShare(Float32(x)))),
        };
    }
    if let Some(n) = c.grid_columns {
        arch = arch.with_grid_columns(GridColumns(UInt32(n)));
    }
    let path = format!("container/{id}");
    rec.log(path.as_str(), &arch)?;
    Ok(path)
}

/// Sends the layout rooted at `root` to `rec` as its active and default blueprint, with the
/// side panels collapsed and the time panel (collapsed too) following `timeline`.
pub fn send(rec: &RecordingStream, root: &Container, timeline: &str) -> RecordingStreamResult<()> {
    let app = rec
        .store_info()
        .map(|i| i.application_id().clone())
        .unwrap_or_else(|| APP_ID.into());
    let (bp, storage) = RecordingStreamBuilder::new(app)
        .recording_id(RecordingId::random())
        .blueprint()
        .memory()?;
    // The viewer identifies blueprint data by this timeline.
    bp.set_time_sequence("blueprint", 0);
    let root_id = Uuid::new_v4();
    log_container_with_id(&bp, root, root_id)?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new().with_root_container(RootContainer(root_id.into())),
    )?;
    for panel in ["blueprint_panel", "selection_panel"] {
        bp.log(
            panel,
            &PanelBlueprint::new().with_state(PanelState::Collapsed),
        )?;
    }
    bp.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TimelineName(timeline.into()))
            .with_play_state(PlayState::Following),
    )?;
    let msgs: Vec<LogMsg> = storage.take();
    let Some(id) = msgs.first().map(|m| m.store_id().clone()) else {
        return Ok(());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id: id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

/// A time series view of the joints' series under `origin`; their legend is hidden (colour
/// = joint, as on the arm in 3D; hovering names a series), so it covers no curve.
fn joint_series(name: &str, origin: &str) -> View {
    View::time_series(name, origin).property("PlotLegend", &PlotLegend::new().with_visible(false))
}

/// The default layout at the viewer's default window (1400 × 900), four columns: the arm in
/// 3D above the poles in the complex plane (all of them, and zoomed on the imaginary axis);
/// the joint angles, the residual and the velocities; the torques, the fault's torque, the
/// stops' torque and the flags; the parameters, the events and, in tabs, the frozen-time poles over time, the
/// accelerations and the end effector.
///
/// The parameters take the top right corner, where the viewer shows its notifications for
/// the first seconds: what they cover there is the least needed at a glance.
pub fn default_layout() -> Container {
    let (z0, z1) = ZOOM_RE;
    let full = View::spatial_2d(
        "poles [1/s]: open, closed (design), frozen-time; green: Re < 0",
        "poles/plane",
    )
    .contents(["+ $origin/**", "- $origin/zoom/**"]);
    let zoom = View::spatial_2d("poles near the imaginary axis [1/s]", "poles/plane")
        .contents(["+ $origin/**", "- $origin/full/**"])
        .property(
            "VisualBounds2D",
            &VisualBounds2D::new(re_sdk_types::datatypes::Range2D {
                x_range: [z0, z1].into(),
                y_range: [-ZOOM_IM, ZOOM_IM].into(),
            }),
        );
    let left = Container::vertical([
        View::spatial_3d("arm: actual, desired (ghost), end-effector path", "arm")
            .property(
                "EyeControls3D",
                &EyeControls3D::new()
                    .with_kind(Eye3DKind::Orbital)
                    .with_position([1.55, -1.95, 1.3])
                    .with_look_target([0.0, 0.0, 0.45])
                    .with_eye_up([0.0, 0.0, 1.0]),
            )
            // Everything up to the time cursor: the end-effector path is logged one
            // segment per pose. (The links' geometry is static and their frames are taken
            // at the cursor.)
            .property(
                "VisibleTimeRanges",
                &VisibleTimeRanges::new([VisibleTimeRange {
                    timeline: TIMELINE.into(),
                    range: TimeRange {
                        start: TimeRangeBoundary::Infinite,
                        end: TimeRangeBoundary::AT_CURSOR,
                    },
                }]),
            )
            .into(),
        full.into(),
        zoom.into(),
    ])
    .shares([4.4, 2.3, 2.3]);
    let motion = Container::vertical([
        joint_series("joint angles q [rad]; thin: desired", "joints").into(),
        joint_series("residual e = q_des - q [rad]", "residuals").into(),
        joint_series("velocities qd [rad/s]; thin: desired", "velocities").into(),
    ]);
    let drive = Container::vertical([
        joint_series("torques [N.m]: applied; thin: commanded", "torques")
            .contents(["+ $origin/applied", "+ $origin/commanded"])
            .into(),
        joint_series("fault torque [N.m]", "torques/fault").into(),
        joint_series("torque of the mechanical stops [N.m]", "torques/stop").into(),
        joint_series("flags: 1 = on (names in the events)", "flags").into(),
    ]);
    let more = Container::tabs([
        Container::vertical([
            joint_series("frozen-time poles: real parts [1/s]", "poles/frozen/re").into(),
            joint_series(
                "frozen-time poles: imaginary parts [1/s]",
                "poles/frozen/im",
            )
            .into(),
        ])
        .named("frozen poles")
        .into(),
        joint_series("accelerations qdd [rad/s^2]", "accelerations").into(),
        View::time_series("end effector [m]", "end_effector").into(),
    ]);
    let right = Container::vertical([
        // The parameters of every producer in one document (a view shows one document).
        View::text_document("parameters", PARAMETERS)
            .contents(["$origin"])
            .into(),
        View::text_log("events", EVENTS).into(),
        more.into(),
    ])
    .shares([3.4, 3.0, 3.6]);
    Container::horizontal([left.into(), motion.into(), drive.into(), right.into()])
        .shares([3.6, 3.1, 3.1, 3.2])
}
