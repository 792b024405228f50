//! The plugin registry.
//!
//! Every extension point of btcs (beam elements, loads, integrators, criteria, …) is a small
//! trait whose implementations are chosen in the scenario by a `type = "…"` key. Deserialisation
//! goes through [`typetag`]; *discovery* goes through this registry, because typetag keeps its
//! own table private. Each implementation submits one [`PluginDescriptor`] with
//! [`register_plugin!`](crate::register_plugin) right beside its `impl`, so the list printed by
//! `btcs plugins`, the JSON Schema and the strict key check can never drift from the code.
//!
//! The descriptor also carries the plugin's JSON Schema. typetag buffers the content of an
//! internally tagged table before handing it to the concrete type, so unknown keys inside a
//! plugin table pass silently and type errors lose the key's name. The scenario loader
//! therefore validates every document against the schema assembled from these descriptors
//! ([`one_of_plugins`]) before deserialising it, which names the key, line and expectation.

use schemars::{JsonSchema, Schema, SchemaGenerator};

#[doc(hidden)]
pub mod __private {
    pub use inventory;
}

/// The extension points known to the engine crates. Crates further down the pipeline add
/// their own kinds by name; the string is what `btcs plugins` groups by.
pub mod kind {
    /// Beam finite-element formulations ([`crate::BeamElement`]).
    pub const BEAM_ELEMENT: &str = "beam-element";
    /// Loads moving over the structure ([`crate::Load`]).
    pub const LOAD: &str = "load";
    /// Laws of resilient layers: pads, ballast, beds ([`crate::FoundationLaw`]).
    pub const FOUNDATION_LAW: &str = "foundation-law";
    /// Time-integration schemes (trait in `btcs-integrators`).
    pub const INTEGRATOR: &str = "integrator";
    /// Criteria evaluated on a response (trait in `btcs-criteria`).
    pub const CRITERION: &str = "criterion";
}

/// What the registry knows of one plugin.
pub struct PluginDescriptor {
    /// Extension point, one of [`kind`] or a downstream crate's own.
    pub kind: &'static str,
    /// The value of `type` that selects it in a scenario.
    pub name: &'static str,
    /// One line saying what it is.
    pub summary: &'static str,
    /// A complete inline TOML table that selects and configures it, e.g.
    /// `{ type = "newmark", beta = 0.25, gamma = 0.5 }`. A test deserialises every example.
    pub example: &'static str,
    /// JSON Schema of its parameters (descriptions carry the units).
    pub schema: fn(&mut SchemaGenerator) -> Schema,
}

inventory::collect!(PluginDescriptor);

/// All registered plugins, sorted by kind then name (deterministic listing).
pub fn plugins() -> Vec<&'static PluginDescriptor> {
    let mut all: Vec<_> = inventory::iter::<PluginDescriptor>.into_iter().collect();
    all.sort_by(|a, b| (a.kind, a.name).cmp(&(b.kind, b.name)));
    all
}

/// The plugins of one kind, sorted by name.
pub fn plugins_of(kind: &str) -> Vec<&'static PluginDescriptor> {
    plugins().into_iter().filter(|d| d.kind == kind).collect()
}

/// Looks a plugin up by kind and name.
pub fn find_plugin(kind: &str, name: &str) -> Option<&'static PluginDescriptor> {
    plugins().into_iter().find(|d| d.kind == kind && d.name == name)
}

/// The names registered for a kind, for "expected one of …" messages.
pub fn known_names(kind: &str) -> Vec<&'static str> {
    plugins_of(kind).into_iter().map(|d| d.name).collect()
}

/// Schema of a plugin's parameter struct, used by [`PluginDescriptor::schema`].
pub fn plugin_schema<T: JsonSchema>(generator: &mut SchemaGenerator) -> Schema {
    T::json_schema(generator)
}

/// Registers a plugin implementation with the registry, beside the implementation: a
/// scenario can then name it by `type`, and `btcs plugins` lists it with its schema.
///
/// ```
/// use btcs_model::{Irregularity, register_plugin, registry};
/// use serde::{Deserialize, Serialize};
///
/// /// A rail top that rises linearly, m per m.
/// #[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
/// struct Ramp {
///     /// Slope, m/m.
///     slope: f64,
/// }
///
/// #[typetag::serde(name = "ramp")]
/// impl Irregularity for Ramp {
///     fn elevation(&self, x: f64) -> f64 {
///         self.slope * x
///     }
/// }
///
/// register_plugin! {
///     kind: btcs_model::vehicle::kinds::IRREGULARITY,
///     name: "ramp",
///     ty: Ramp,
///     summary: "a rail top rising linearly",
///     example: r#"{ type = "ramp", slope = 1e-4 }"#,
/// }
///
/// let found = registry::plugins().into_iter().find(|d| d.name == "ramp").unwrap();
/// assert_eq!(found.kind, btcs_model::vehicle::kinds::IRREGULARITY);
/// let r: Box<dyn Irregularity> = toml::from_str::<toml::Table>(r#"v = { type = "ramp", slope = 1e-4 }"#)
///     .map(|t| t["v"].clone().try_into().unwrap())
///     .unwrap();
/// assert!((r.elevation(10.0) - 1e-3).abs() < 1e-15);
/// ```
#[macro_export]
macro_rules! register_plugin {
    (kind: $kind:expr, name: $name:literal, ty: $ty:ty, summary: $summary:literal, example: $example:expr $(,)?) => {
        $crate::registry::__private::inventory::submit! {
            $crate::registry::PluginDescriptor {
                kind: $kind,
                name: $name,
                summary: $summary,
                example: $example,
                schema: $crate::registry::plugin_schema::<$ty>,
            }
        }
    };
}

/// Schema keyword that marks a plugin slot and names its kind.
pub const PLUGIN_KIND_KEY: &str = "x-btcs-plugin-kind";

/// Builds the JSON Schema of a trait-object slot: `oneOf` the registered plugins of `kind`,
/// each with its `type` tag required. Used by the `JsonSchema` impls of `Box<dyn Trait>`.
pub fn one_of_plugins(generator: &mut SchemaGenerator, kind: &str) -> Schema {
    let variants: Vec<serde_json::Value> = plugins_of(kind)
        .into_iter()
        .map(|d| {
            let mut s = (d.schema)(generator);
            let obj = s.ensure_object();
            obj.insert("description".into(), serde_json::Value::String(d.summary.to_string()));
            let props = obj.entry("properties").or_insert_with(|| serde_json::json!({}));
            if let Some(p) = props.as_object_mut() {
                p.insert("type".into(), serde_json::json!({ "const": d.name, "description": "plugin name" }));
            }
            let req = obj.entry("required").or_insert_with(|| serde_json::json!([]));
            if let Some(r) = req.as_array_mut() {
                r.push(serde_json::Value::String("type".into()));
            }
            s.to_value()
        })
        .collect();
    let mut schema = Schema::default();
    schema.insert("oneOf".into(), serde_json::Value::Array(variants));
    // Marks the slot for validators: the `type` key selects the branch.
    schema.insert(PLUGIN_KIND_KEY.into(), serde_json::Value::String(kind.to_string()));
    schema.insert(
        "description".into(),
        serde_json::Value::String(format!("a `{kind}` plugin, selected by its `type` key")),
    );
    schema
}

/// Implements `JsonSchema` for `Box<dyn $trait>` as `oneOf` the registered plugins of `$kind`.
#[macro_export]
macro_rules! plugin_slot_schema {
    ($trait:path, $kind:expr, $schema_name:literal) => {
        impl ::schemars::JsonSchema for ::std::boxed::Box<dyn $trait> {
            fn schema_name() -> ::std::borrow::Cow<'static, str> {
                ::std::borrow::Cow::Borrowed($schema_name)
            }
            fn json_schema(generator: &mut ::schemars::SchemaGenerator) -> ::schemars::Schema {
                $crate::registry::one_of_plugins(generator, $kind)
            }
        }
    };
}
