# N-1 study of the Direttissima (EN 50388 asks for every single substation outage): the
# base, then each substation out of service in turn. The morning peak 07:00-08:00 only,
# so that the sweep finishes in minutes on a laptop (a full day is ~1.5 min per run on
# 2 cores); remove `window` for the whole day.
name: direttissima-n-1
study: n-1
scenario: ../direttissima.yaml
window: {from: "07:00", until: "08:00"}
