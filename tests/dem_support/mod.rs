//! Scenes the native-engine tests share.

use wetdem::dem::mesh::Mesh;
use wetdem::dem::wall::{Shape, Wall, WallSize, Walls};

/// One fixed, large wall named `plate` of material 1, made of `shapes` and/or `mesh`.
pub fn one_wall(shapes: Vec<Shape>, mesh: Option<Mesh>) -> Walls {
    let mut walls = Walls::default();
    let group = walls.add_group(None);
    let wall = Wall {
        name: "plate".into(),
        material: 1,
        group,
        removed_at: None,
        size: WallSize::Large,
        area: 0.0,
    };
    walls.add_wall(wall, shapes, mesh);
    walls
}
