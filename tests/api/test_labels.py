from tests.api.helpers import CHAIR, TISSUE_BOX, assert_problem, at, counts


def test_create_list_get_patch_delete_a_label(client):
    r = client.post("/v1/labels", json={**TISSUE_BOX, "aliases": ["tissues", "kleenex"]})
    assert r.status_code == 201
    label = r.json()
    assert r.headers["ETag"] == '"1"' and r.headers["Location"] == f"/v1/labels/{label['id']}"
    assert label["name"] == "tissue box" and label["aliases"] == ["tissues", "kleenex"]
    assert label["position"] == TISSUE_BOX["position"] and label["created_by"] == "hololens-1"

    assert [x["id"] for x in client.get("/v1/labels").json()] == [label["id"]]
    got = client.get(f"/v1/labels/{label['id']}")
    assert got.json() == label and got.headers["ETag"] == '"1"'

    r = client.patch(f"/v1/labels/{label['id']}", json={"name": "Tissues", "position": at(-1.0, 2.0)})
    assert r.status_code == 200 and r.headers["ETag"] == '"3"'  # rename + move: two events
    assert r.json()["name"] == "Tissues" and r.json()["position"] == at(-1.0, 2.0)
    types = [e["type"] for e in client.get("/v1/events", params={"stream_id": label["id"]}).json()["events"]]
    assert types == ["LabelCreated", "LabelRenamed", "LabelMoved"]

    r = client.delete(f"/v1/labels/{label['id']}")
    assert r.status_code == 200 and r.json()["deleted"] is True
    assert client.get("/v1/labels").json() == []
    assert [x["id"] for x in client.get("/v1/labels", params={"include_deleted": True}).json()] == [label["id"]]
    gone = assert_problem(client.get(f"/v1/labels/{label['id']}"), 404)
    assert f"/v1/events/{gone['deleted_seq']}/undo" in gone["detail"]


def test_label_names_and_aliases_are_unique_case_insensitively(client):
    client.post("/v1/labels", json={**TISSUE_BOX, "aliases": ["tissues"]})
    before = counts(client)
    assert_problem(client.post("/v1/labels", json={**CHAIR, "name": "Tissue Box"}), 409)
    assert_problem(client.post("/v1/labels", json={**CHAIR, "aliases": ["TISSUES"]}), 409)
    assert counts(client) == before
    chair = client.post("/v1/labels", json=CHAIR).json()
    assert_problem(client.patch(f"/v1/labels/{chair['id']}", json={"name": "tissues"}), 409)
    assert counts(client)[0] == before[0] + 1


def test_a_deleted_labels_name_can_be_used_again(client):
    first = client.post("/v1/labels", json=CHAIR).json()
    client.delete(f"/v1/labels/{first['id']}")
    again = client.post("/v1/labels", json={**CHAIR, "name": "Chair"})
    assert again.status_code == 201 and again.json()["id"] != first["id"]


def test_client_chosen_guid_is_kept_and_a_second_create_with_it_conflicts(client):
    gid = "6f1c2f0e-1d2b-4c3a-9e8f-7a6b5c4d3e2f"
    assert client.post("/v1/labels", json={**CHAIR, "id": gid}).json()["id"] == gid
    assert_problem(client.post("/v1/labels", json={**TISSUE_BOX, "id": gid}), 409)


def test_patch_that_changes_nothing_records_nothing(client):
    chair = client.post("/v1/labels", json=CHAIR).json()
    before = counts(client)
    r = client.patch(f"/v1/labels/{chair['id']}", json={"name": "chair", "position": CHAIR["position"]})
    assert r.status_code == 200 and r.json()["version"] == 1
    assert counts(client) == before
