//! The deformed beam along its span: positions of the centroidal axis in the floating and the
//! inertial frame, interpolated within each element by the element's own shape functions
//! (FORMULATION.md §2), so that a plotted shape is the finite-element solution itself.

use super::mesh::gather;
use super::{Assembly, ElementKernel, FreeAssembly, HubKernel};
use crate::beam::BeamModel;
use crate::error::Error;
use crate::numeric::shape_at;
use crate::params::BeamParams;

/// One point of the deformed centroidal axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShapePoint {
    /// The undeformed station `x` (m from the hub axis).
    pub x: f64,
    /// The deformed position `(x + u_x, u_y)` in the floating frame (m).
    pub floating: [f64; 2],
    /// The same point in the inertial frame, turned by the hub angle `theta(t)` (m).
    pub inertial: [f64; 2],
}

/// The position `s = (x + u_x, u_y)` of element `k`'s axis at `xi` in `[0, 1]`.
fn axis_point<K: ElementKernel>(
    kernel: &K,
    k: usize,
    x_a: f64,
    l: f64,
    xi: f64,
    e: &[f64; 6],
) -> [f64; 2] {
    let s = shape_at(xi, l, kernel.shear_parameter(k));
    let dot = |n: &[f64; 6]| n.iter().zip(e).map(|(a, b)| a * b).sum::<f64>();
    [x_a + xi * l + dot(&s.nx0), dot(&s.ny)]
}

/// `R(theta) s`.
fn turned(theta: f64, s: [f64; 2]) -> [f64; 2] {
    let (sin, cos) = theta.sin_cos();
    [cos * s[0] - sin * s[1], sin * s[0] + cos * s[1]]
}

/// The deformed axis of the beam of `kernel` with elastic coordinates `q`, its frame at hub
/// angle `theta`: `per_element` intervals per element, root to tip.
pub(super) fn axis<K: ElementKernel>(
    kernel: &K,
    params: &BeamParams,
    theta: f64,
    q: &[f64],
    per_element: usize,
) -> Result<Vec<ShapePoint>, Error> {
    if per_element == 0 {
        return Err(Error::InvalidInput {
            field: "per_element",
            reason: "needs at least one interval per element".into(),
        });
    }
    let ne = kernel.elements();
    let cap = crate::beam::MAX_OUTPUT_POINTS;
    if ne
        .checked_mul(per_element)
        .is_none_or(|intervals| intervals >= cap)
    {
        return Err(Error::InvalidInput {
            field: "per_element",
            reason: format!(
                "{per_element} intervals on each of {ne} elements exceed the {cap} points a \
                 shape can have"
            ),
        });
    }
    if q.len() < 3 * ne {
        return Err(Error::InvalidInput {
            field: "y",
            reason: format!("has {} entries for {} coordinates", q.len(), 3 * ne),
        });
    }
    let l = params.length / ne as f64;
    let mut points = Vec::with_capacity(ne * per_element + 1);
    for k in 0..ne {
        let e = gather(q, k);
        let x_a = params.hub_radius + k as f64 * l;
        // Each element's end is the next one's start; the last element closes at the tip.
        let last = if k + 1 == ne {
            per_element
        } else {
            per_element - 1
        };
        for i in 0..=last {
            let xi = i as f64 / per_element as f64;
            let floating = axis_point(kernel, k, x_a, l, xi, &e);
            points.push(ShapePoint {
                x: x_a + xi * l,
                floating,
                inertial: turned(theta, floating),
            });
        }
    }
    Ok(points)
}

/// The number of coordinates `n` of `y` when it is a state of `2 n` entries or the `n`
/// coordinates alone; an error naming both lengths otherwise.
fn coordinates_of(y: &[f64], n: usize) -> Result<usize, Error> {
    if y.len() == n || y.len() == 2 * n {
        Ok(n)
    } else {
        Err(Error::InvalidInput {
            field: "y",
            reason: format!(
                "has {} entries: a state of this assembly has {} (its coordinates alone {n})",
                y.len(),
                2 * n
            ),
        })
    }
}

impl<K: ElementKernel> Assembly<K> {
    /// The deformed centroidal axis at time `t` in the state `y = [q, q']` (or of the
    /// coordinates `q` alone): `per_element` intervals in every element (at least 1), from the
    /// root to the tip, with the hub angle of the prescribed rotation for the inertial
    /// positions. An error if `y` has another length.
    pub fn deformed_shape(
        &self,
        t: f64,
        y: &[f64],
        per_element: usize,
    ) -> Result<Vec<ShapePoint>, Error> {
        let q = &y[..coordinates_of(y, self.dof())?];
        axis(
            self.kernel(),
            self.params(),
            self.rotation().at(t).theta,
            q,
            per_element,
        )
    }
}

impl<K: HubKernel> FreeAssembly<K> {
    /// The deformed centroidal axis in the state `y = [theta, q, w, q']` (or of the
    /// coordinates `[theta, q]` alone; see [`Assembly::deformed_shape`]); the hub angle is
    /// the state's.
    pub fn deformed_shape(&self, y: &[f64], per_element: usize) -> Result<Vec<ShapePoint>, Error> {
        let o = coordinates_of(y, self.coordinates())?;
        axis(self.kernel(), self.params(), y[0], &y[1..o], per_element)
    }
}
