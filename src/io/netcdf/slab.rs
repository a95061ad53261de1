//! Slab reads: the picked index ranges of a variable, unpacked and masked
//! as CF says, laid out in the house order (time, depth, lat, lon).

use netcdf_reader::{NcFile, NcSliceInfo, NcSliceInfoElem, NcVariable};

use super::axes::{AxisPick, Dim, Role};
use crate::io::mission::MAX_CURRENT_MPS;

/// Index ranges to read on each role (time and depth as plain ranges).
#[derive(Clone, Copy)]
pub struct Picks<'a> {
    /// Time indices (start, end exclusive).
    pub time: (usize, usize),
    /// Depth indices (start, end exclusive).
    pub depth: (usize, usize),
    /// Latitude pick.
    pub lat: &'a AxisPick,
    /// Longitude pick.
    pub lon: &'a AxisPick,
    /// The member's index on a member dimension (0 without one).
    pub member: usize,
}

/// One component's values, per member.
pub type PerMember = Vec<Vec<f64>>;

/// Reads both velocity components `uv` of every member (one slab read
/// per member and component; `members` empty: one field), times their
/// scales to m/s, refusing a value faster than sea water may flow.
/// Returns (east, north), each per member.
pub fn read_members(
    file: &NcFile,
    uv: [&NcVariable; 2],
    scale: [f64; 2],
    dims: &[Dim],
    p: &Picks<'_>,
    members: &[String],
) -> Result<(PerMember, PerMember), String> {
    let nm = members.len().max(1);
    let (mut east, mut north) = (Vec::with_capacity(nm), Vec::with_capacity(nm));
    for member in 0..nm {
        let picks = Picks { member, ..*p };
        let mut both = [
            read_slab(file, uv[0], dims, &picks)?,
            read_slab(file, uv[1], dims, &picks)?,
        ];
        for ((vals, s), var) in both.iter_mut().zip(scale).zip(uv) {
            for (k, x) in vals.iter_mut().enumerate() {
                *x *= s;
                // The missions' JSON cap: a faster current is not sea water,
                // and the route's cost table grows with the current's speed.
                if x.abs() > MAX_CURRENT_MPS {
                    let of = members
                        .get(member)
                        .map_or(String::new(), |m| format!(" of {m}"));
                    return Err(format!(
                        "`{}` holds {x} m/s (value {k} of the box read{of}), beyond the {MAX_CURRENT_MPS} m/s a sea water velocity may have",
                        var.name()
                    ));
                }
            }
        }
        let [e, n] = both;
        east.push(e);
        north.push(n);
    }
    Ok((east, north))
}

/// NetCDF's default fills (about 9.97e36) and other absurd magnitudes are
/// missing data, whether or not the file declares them.
const FILL_ABOVE: f64 = 1e30;

/// Reads `var` over the picks: values (NaN where missing) in the order
/// [time][depth][lat][lon] with latitudes and longitudes increasing; roles
/// the variable lacks count as size one.
pub fn read_slab(
    file: &NcFile,
    var: &NcVariable,
    dims: &[Dim],
    p: &Picks<'_>,
) -> Result<Vec<f64>, String> {
    let nt = p.time.1 - p.time.0;
    let nz = p.depth.1 - p.depth.0;
    let (ny, nx) = (p.lat.len(), p.lon.len());
    let mut out = vec![f64::NAN; nt * nz * ny * nx];
    let (lat_run, lat_rev) = (p.lat.runs[0], p.lat.reversed);
    let mut j_off = 0;
    for &(s, e) in &p.lon.runs {
        let sel: Vec<NcSliceInfoElem> = dims
            .iter()
            .map(|d| {
                let (a, b) = match d.role {
                    Role::Time => p.time,
                    Role::Depth => p.depth,
                    Role::Lat => lat_run,
                    Role::Lon => (s, e),
                    Role::Single => (0, 1),
                    Role::Member => (p.member, p.member + 1),
                };
                NcSliceInfoElem::Slice {
                    start: a as u64,
                    end: b as u64,
                    step: 1,
                }
            })
            .collect();
        let arr = file
            .read_variable_slice_unpacked_masked(var.name(), &NcSliceInfo { selections: sel })
            .map_err(|e| format!("reading `{}`: {e}", var.name()))?;
        let shape = arr.shape().to_vec();
        let vals: Vec<f64> = arr.iter().copied().collect();
        // A file whose dimension lengths disagree with its data (a cut or
        // corrupt header) can give fewer values than the slab asked for:
        // refused, never indexed past (found by fuzz/netcdf_currents).
        let asked: Vec<usize> = dims
            .iter()
            .map(|d| match d.role {
                Role::Time => nt,
                Role::Depth => nz,
                Role::Lat => lat_run.1 - lat_run.0,
                Role::Lon => e - s,
                Role::Single | Role::Member => 1,
            })
            .collect();
        if shape != asked || vals.len() != asked.iter().product::<usize>() {
            return Err(format!(
                "reading `{}`: the file gave {} values in shape {shape:?} for a slab of shape {asked:?}: its dimensions do not match its data",
                var.name(),
                vals.len()
            ));
        }
        // Strides of the read array in its own (file) dimension order.
        let mut strides = vec![1usize; shape.len()];
        for k in (0..shape.len().saturating_sub(1)).rev() {
            strides[k] = strides[k + 1] * shape[k + 1];
        }
        let stride_of = |r: Role| {
            dims.iter()
                .position(|d| d.role == r)
                .map_or(0, |k| strides[k])
        };
        let (st, sz, sy, sx) = (
            stride_of(Role::Time),
            stride_of(Role::Depth),
            stride_of(Role::Lat),
            stride_of(Role::Lon),
        );
        let run_nx = e - s;
        for t in 0..nt {
            for z in 0..nz {
                for i in 0..ny {
                    let fi = if lat_rev { ny - 1 - i } else { i };
                    for jj in 0..run_nx {
                        let fj = if p.lon.reversed { run_nx - 1 - jj } else { jj };
                        let v = vals[t * st + z * sz + fi * sy + fj * sx];
                        let v = if v.abs() >= FILL_ABOVE { f64::NAN } else { v };
                        out[((t * nz + z) * ny + i) * nx + j_off + jj] = v;
                    }
                }
            }
        }
        j_off += run_nx;
    }
    Ok(out)
}
