//! The model files under `models/`, compiled into the binary so that `wbc` runs from any
//! directory and a copied binary still finds its robot.

/// One bundled file: its name under `models/` and its text.
#[derive(Debug, Clone, Copy)]
pub struct Asset {
    /// File name, as other model files refer to it (e.g. in `<include file=…>`).
    pub name: &'static str,
    /// The file's content.
    pub text: &'static str,
}

/// HRP-4 in MJCF (`models/hrp4.xml`).
pub const HRP4: Asset = Asset {
    name: "hrp4.xml",
    text: include_str!("../../models/hrp4.xml"),
};

/// HRP-4 standing on a floor (`models/scene_floor.xml`, includes `hrp4.xml`).
pub const SCENE_FLOOR: Asset = Asset {
    name: "scene_floor.xml",
    text: include_str!("../../models/scene_floor.xml"),
};

/// HRP-4 and a box to push (`models/scene_push_box.xml`).
pub const SCENE_PUSH_BOX: Asset = Asset {
    name: "scene_push_box.xml",
    text: include_str!("../../models/scene_push_box.xml"),
};

/// HRP-4 and a fridge door (`models/scene_fridge.xml`).
pub const SCENE_FRIDGE: Asset = Asset {
    name: "scene_fridge.xml",
    text: include_str!("../../models/scene_fridge.xml"),
};

/// HRP-4 and a measuring box with a force sensor (`models/scene_force_sensor.xml`).
pub const SCENE_FORCE_SENSOR: Asset = Asset {
    name: "scene_force_sensor.xml",
    text: include_str!("../../models/scene_force_sensor.xml"),
};

/// HRP-4 and a wheeled cart with a handle (`models/scene_cart.xml`).
pub const SCENE_CART: Asset = Asset {
    name: "scene_cart.xml",
    text: include_str!("../../models/scene_cart.xml"),
};

/// Every bundled file, for loaders that resolve includes among them.
pub const ALL: &[Asset] = &[
    HRP4,
    SCENE_FLOOR,
    SCENE_PUSH_BOX,
    SCENE_FRIDGE,
    SCENE_FORCE_SENSOR,
    SCENE_CART,
];

/// The bundled scenes by the name the CLI takes.
pub fn scene(name: &str) -> Option<Asset> {
    match name {
        "floor" => Some(SCENE_FLOOR),
        _ => None,
    }
}

/// Names accepted by [`scene`].
pub const SCENE_NAMES: &[&str] = &["floor"];
