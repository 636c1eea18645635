//! Draws the bundled maps reproducibly: `cargo run -p sim --example draw_maps`.
//!
//! Writes `autopilot/maps/<name>.png` (thesis colours: red occupied, green low, blue free) and
//! `autopilot/maps/<name>.toml` (resolution, origin, start pose, berths). Shapes are given in
//! world coordinates (x north, y east, metres); a cell is filled when its centre lies inside.
//! The berths are checked here: clear of everything by hull radius + 0.1 m, within 0.5 m of a
//! quay face.

use anyhow::{ensure, Context};
use autopilot::world::{GridGeometry, Terrain, TerrainGrid};
use std::fmt::Write as _;
use std::path::PathBuf;

const HULL_RADIUS_M: f64 = 0.274;

struct Canvas {
    grid: TerrainGrid,
}

impl Canvas {
    fn new(rows: usize, cols: usize, res: f64, origin: [f64; 2]) -> anyhow::Result<Self> {
        Ok(Self {
            grid: TerrainGrid::free(GridGeometry::new(rows, cols, res, origin))?,
        })
    }

    /// Fills cells whose centre is in [x0, x1] × [y0, y1].
    fn rect(&mut self, x0: f64, x1: f64, y0: f64, y1: f64, t: Terrain) {
        self.fill(t, |x, y| x >= x0 && x <= x1 && y >= y0 && y <= y1);
    }

    /// Fills an ellipse-ish boat hull centred at (x, y), `length` along north if `along_x`.
    fn boat(&mut self, x: f64, y: f64, length: f64, beam: f64, along_x: bool, t: Terrain) {
        let (a, b) = if along_x {
            (length / 2.0, beam / 2.0)
        } else {
            (beam / 2.0, length / 2.0)
        };
        self.fill(t, |px, py| {
            let (dx, dy) = ((px - x) / a, (py - y) / b);
            dx * dx + dy * dy <= 1.0
        });
    }

    /// Border wall `thickness` metres thick around the whole map.
    fn border(&mut self, thickness: f64) {
        let [x0, x1, y0, y1] = self.grid.geometry().extent_ned();
        self.fill(Terrain::Occupied, |x, y| {
            x < x0 + thickness || x > x1 - thickness || y < y0 + thickness || y > y1 - thickness
        });
    }

    fn fill(&mut self, t: Terrain, inside: impl Fn(f64, f64) -> bool) {
        let g = *self.grid.geometry();
        for cell in g.cells() {
            let [x, y] = g.cell_center_ned(cell);
            if inside(x, y) {
                self.grid.set(cell, t);
            }
        }
    }

    /// Distance from a point to the nearest blocking cell [m].
    fn clearance(&self, x: f64, y: f64) -> f64 {
        let g = self.grid.geometry();
        g.cells()
            .filter(|c| self.grid.get(*c).is_some_and(Terrain::blocks_hull))
            .map(|c| {
                let [x0, x1, y0, y1] = g.cell_bounds_ned(c);
                (x.clamp(x0, x1) - x).hypot(y.clamp(y0, y1) - y)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

struct Berth {
    name: &'static str,
    x: f64,
    y: f64,
    heading_deg: f64,
    side: &'static str,
}

struct Map {
    name: &'static str,
    canvas: Canvas,
    start: (f64, f64, f64),
    berths: Vec<Berth>,
}

/// 256 × 256 cells at 0.1 m: a closed harbour with a breakwater, two piers, quays, moored boats
/// (red, seen by the lidar) and low boats (green, ultrasonic only), and free berths.
fn harbour() -> anyhow::Result<Map> {
    use Terrain::{Low, Occupied};
    let mut c = Canvas::new(256, 256, 0.1, [0.0, 0.0])?;
    c.border(0.3);
    // West quay (land along the west edge) and north quay.
    c.rect(0.0, 25.6, 0.0, 2.0, Occupied);
    c.rect(23.0, 25.6, 0.0, 25.6, Occupied);
    // Breakwater across the south, entrance between the west quay and y = 6 m.
    c.rect(4.0, 4.8, 6.0, 25.6, Occupied);
    // Pier 1 from the west quay eastwards; pier 2 from the north quay southwards.
    c.rect(16.0, 17.0, 2.0, 12.0, Occupied);
    c.rect(11.0, 23.0, 16.0, 17.0, Occupied);
    // Moored boats (tall: the lidar sees them), with free berths left between them.
    c.boat(17.55, 4.0, 1.6, 0.7, false, Occupied); // north side of pier 1
    c.boat(17.55, 11.0, 1.6, 0.7, false, Occupied);
    c.boat(15.45, 5.0, 1.6, 0.7, false, Occupied); // south side of pier 1
    c.boat(15.45, 9.5, 1.6, 0.7, false, Occupied);
    c.boat(19.0, 17.55, 1.6, 0.7, true, Occupied); // east side of pier 2
    c.boat(14.0, 15.45, 1.6, 0.7, true, Occupied); // west side of pier 2
    c.boat(6.5, 2.45, 1.8, 0.8, true, Occupied); // west quay, near the entrance
    c.boat(12.5, 2.45, 1.6, 0.7, true, Occupied);
    // Low boats (below the lidar plane: only the ultrasonic sensors see them).
    c.boat(20.0, 2.4, 1.0, 0.5, true, Low); // west quay
    c.boat(17.4, 7.5, 0.9, 0.5, false, Low); // pier 1 north side, between boats
    c.boat(22.55, 20.0, 1.0, 0.5, false, Low); // under the north quay, east
    c.boat(9.0, 12.0, 0.8, 0.4, true, Low); // drifting in the basin
    c.boat(8.0, 20.5, 0.8, 0.4, false, Low);
    c.boat(2.0, 14.0, 1.0, 0.5, false, Low); // outside the breakwater
                                             // Berths: hull centre 0.42 m from the quay face (clear by 0.146 m).
    let d = 0.42;
    let berths = vec![
        Berth {
            name: "pier1-north",
            x: 17.0 + d,
            y: 9.3,
            heading_deg: 90.0,
            side: "starboard",
        },
        Berth {
            name: "west-quay",
            x: 9.5,
            y: 2.0 + d,
            heading_deg: 0.0,
            side: "port",
        },
        Berth {
            name: "north-quay",
            x: 23.0 - d,
            y: 12.0,
            heading_deg: 0.0,
            side: "bow",
        },
        Berth {
            name: "pier2-east",
            x: 14.5,
            y: 17.0 + d,
            heading_deg: 180.0,
            side: "starboard",
        },
    ];
    Ok(Map {
        name: "harbour",
        canvas: c,
        start: (8.0, 10.0, 0.0),
        berths,
    })
}

/// A third of the MC-Lab basin (13 m × 6.45 m inside, 0.1 m walls) at 0.05 m, with the four
/// obstacles of thesis Fig. 6.4: i and ii below the lidar plane (green), iii (the red boat)
/// and iv (two boats stacked) seen by the lidar.
fn basin() -> anyhow::Result<Map> {
    use Terrain::{Low, Occupied};
    let (len, width, wall, res): (f64, f64, f64, f64) = (13.0, 6.45, 0.1, 0.05);
    let rows = ((len + 2.0 * wall) / res).round() as usize;
    let cols = ((width + 2.0 * wall) / res).round() as usize;
    let mut c = Canvas::new(rows, cols, res, [-wall, -wall])?;
    c.border(wall);
    c.boat(3.0, 1.0, 1.0, 0.3, true, Low); // i
    c.boat(9.4, 1.0, 1.0, 0.3, true, Low); // ii (6.4 m further along, Fig. 6.5)
    c.boat(6.0, 5.9, 2.0, 0.7, true, Occupied); // iii: the red boat along the far wall
    c.boat(10.5, 4.0, 1.0, 0.35, true, Occupied); // iv: two boats stacked
    Ok(Map {
        name: "basin",
        canvas: c,
        start: (1.0, 3.2, 0.0),
        berths: Vec::new(),
    })
}

/// 20 m × 20 m of open water at 0.1 m: nothing to see or hit.
fn open() -> anyhow::Result<Map> {
    Ok(Map {
        name: "open",
        canvas: Canvas::new(200, 200, 0.1, [0.0, 0.0])?,
        start: (10.0, 10.0, 0.0),
        berths: Vec::new(),
    })
}

fn metadata(m: &Map) -> anyhow::Result<String> {
    let g = m.canvas.grid.geometry();
    let mut s = String::new();
    writeln!(
        s,
        "# Generated by `cargo run -p sim --example draw_maps`; do not edit."
    )?;
    writeln!(
        s,
        "# Start pose and berths: hull-centre position (NED, m) and heading (deg)."
    )?;
    writeln!(s, "resolution_m = {:?}", g.resolution_m)?;
    writeln!(
        s,
        "origin_ned = [{:?}, {:?}]",
        g.origin_ned[0], g.origin_ned[1]
    )?;
    let (x, y, h) = m.start;
    writeln!(
        s,
        "\n[start]\nx_m = {x:?}\ny_m = {y:?}\nheading_deg = {h:?}"
    )?;
    for b in &m.berths {
        writeln!(
            s,
            "\n[[berths]]\nname = {:?}\nx_m = {:?}\ny_m = {:?}\nheading_deg = {:?}\nside = {:?}",
            b.name,
            (b.x * 1e6).round() / 1e6,
            (b.y * 1e6).round() / 1e6,
            b.heading_deg,
            b.side
        )?;
    }
    Ok(s)
}

fn main() -> anyhow::Result<()> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../autopilot/maps");
    for map in [harbour()?, basin()?, open()?] {
        let (x, y, _) = map.start;
        let start_clear = map.canvas.clearance(x, y);
        ensure!(
            start_clear > HULL_RADIUS_M + 0.1,
            "{}: start too close ({start_clear} m)",
            map.name
        );
        for b in &map.berths {
            let d = map.canvas.clearance(b.x, b.y);
            ensure!(
                (HULL_RADIUS_M + 0.1..=0.5).contains(&d),
                "{} berth {}: clearance {d} m",
                map.name,
                b.name
            );
        }
        let png = dir.join(format!("{}.png", map.name));
        std::fs::write(&png, map.canvas.grid.to_png_bytes()?)
            .with_context(|| format!("writing {}", png.display()))?;
        let toml = dir.join(format!("{}.toml", map.name));
        std::fs::write(&toml, metadata(&map)?)
            .with_context(|| format!("writing {}", toml.display()))?;
        let n = map.canvas.grid.counts();
        println!(
            "{}: {}×{} cells, {} occupied, {} low, {} berths",
            map.name,
            map.canvas.grid.geometry().rows,
            map.canvas.grid.geometry().cols,
            n.occupied,
            n.low,
            map.berths.len()
        );
    }
    Ok(())
}
