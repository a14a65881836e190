// Collision filtering, contact joints and the per-step contact report.
#include <cmath>

#include "engine/world.h"

namespace sparring {

namespace {
int bodyIndexOf(dGeomID g) { return static_cast<int>(reinterpret_cast<intptr_t>(dGeomGetData(g))) - 1; }

Eigen::Vector3d pointVelocity(dBodyID body, const dReal* p) {
  if (!body) return Eigen::Vector3d::Zero();
  dVector3 v;
  dBodyGetPointVel(body, p[0], p[1], p[2], v);
  return {v[0], v[1], v[2]};
}
}  // namespace

// ODE's simple space collides its geoms in list order and moves a geom to the front of
// the list whenever one that was clean is dirtied, so the order (and with it the order
// of the contact constraints, on which QuickStep's result depends) carried the history
// of earlier steps through restore(): an MPC rollout depended on the rollout its worker
// ran before. The pairs are visited in one fixed order instead: every bone against the
// ground, then bone pairs by index whose boxes overlap.
void World::collideAll() {
  const size_t n = geoms_.size();
  aabbs_.resize(n);
  for (size_t i = 0; i < n; ++i) dGeomGetAABB(geoms_[i], aabbs_[i].data());
  if (groundGeom_)
    for (size_t i = 0; i < n; ++i) collide(geoms_[i], groundGeom_);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const auto& a = aabbs_[i];
      const auto& b = aabbs_[j];
      if (a[0] > b[1] || b[0] > a[1] || a[2] > b[3] || b[2] > a[3] || a[4] > b[5] || b[4] > a[5]) continue;
      collide(geoms_[i], geoms_[j]);
    }
}

void World::collide(dGeomID g1, dGeomID g2) {
  const int i1 = bodyIndexOf(g1), i2 = bodyIndexOf(g2);
  dBodyID b1 = i1 >= 0 ? bodies_[i1] : nullptr, b2 = i2 >= 0 ? bodies_[i2] : nullptr;
  // Two immovable sides (ground, anchored roots) cannot exchange impulses.
  const bool moves1 = b1 && !dBodyIsKinematic(b1), moves2 = b2 && !dBodyIsKinematic(b2);
  if (!moves1 && !moves2) return;
  if (i1 >= 0 && i2 >= 0 && bodyCharacter_[i1] == bodyCharacter_[i2]) {
    const RuntimeCharacter& rc = characters_[bodyCharacter_[i1]];
    if (!character(bodyCharacter_[i1]).bonesCollide(i1 - rc.firstBody, i2 - rc.firstBody)) return;
  }
  const int n = dCollide(g1, g2, def_.contact.maxPerPair, contactScratch_, sizeof(dContactGeom));
  for (int k = 0; k < n; ++k) {
    // Past the report's capacity the contact still acts (a body whose contacts were
    // skipped sank into the ground and was shot out of it); it is only not reported.
    const bool reported = static_cast<int>(contacts_.size()) < kMaxContacts;
    dContact contact{};
    contact.geom = contactScratch_[k];
    contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM | (def_.contact.bounce > 0 ? dContactBounce : 0);
    contact.surface.mu = def_.contact.friction;
    contact.surface.bounce = def_.contact.bounce;
    contact.surface.bounce_vel = 0.1;
    contact.surface.soft_erp = def_.contact.erp;
    contact.surface.soft_cfm = def_.contact.cfm;
    dJointID joint = dJointCreateContact(world_, contactGroup_, &contact);
    dJointAttach(joint, b1, b2);
    if (!reported) {
      ++droppedContacts_;
      continue;
    }
    dJointFeedback* fb = &feedback_[contacts_.size()];
    *fb = dJointFeedback{};
    dJointSetFeedback(joint, fb);

    // ODE's normal points from g2 into g1. Report the ground (or the lower body
    // index) as side b, and orient the normal from b into a.
    const dContactGeom& cg = contact.geom;
    const bool swap = (i1 < 0) || (i2 >= 0 && i2 < i1);
    const int ia = swap ? i2 : i1, ib = swap ? i1 : i2;
    Contact report;
    report.a = {bodyCharacter_[ia], ia - characters_[bodyCharacter_[ia]].firstBody};
    if (ib >= 0) report.b = {bodyCharacter_[ib], ib - characters_[bodyCharacter_[ib]].firstBody};
    report.position = {cg.pos[0], cg.pos[1], cg.pos[2]};
    report.normal = Eigen::Vector3d(cg.normal[0], cg.normal[1], cg.normal[2]) * (swap ? -1.0 : 1.0);
    report.depth = cg.depth;
    report.relativeVelocity = pointVelocity(ia >= 0 ? bodies_[ia] : nullptr, cg.pos) -
                              pointVelocity(ib >= 0 ? bodies_[ib] : nullptr, cg.pos);
    report.approachSpeed = std::max(0.0, -report.relativeVelocity.dot(report.normal));
    contacts_.push_back(report);
  }
}

void World::finishContactReport() {
  for (size_t k = 0; k < contacts_.size(); ++k) {
    const dJointFeedback& fb = feedback_[k];
    const Eigen::Vector3d n = contacts_[k].normal;
    // The force acts on whichever bodies the joint holds; one of f1, f2 is zero
    // when a side is static, so take the larger normal component.
    const double f1 = std::abs(n.x() * fb.f1[0] + n.y() * fb.f1[1] + n.z() * fb.f1[2]);
    const double f2 = std::abs(n.x() * fb.f2[0] + n.y() * fb.f2[1] + n.z() * fb.f2[2]);
    contacts_[k].normalImpulse = std::max(f1, f2) * def_.timestep;
  }
}

bool World::touchesGround(int c) const {
  if (!groundGeom_) return false;
  const RuntimeCharacter& rc = characters_[c];
  dContactGeom scratch;
  for (int b = 0; b < rc.boneCount; ++b)
    if (dCollide(geoms_[rc.firstBody + b], groundGeom_, 1, &scratch, sizeof scratch) > 0) return true;
  return false;
}

}  // namespace sparring
