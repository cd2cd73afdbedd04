# Not a model: a file of credentials a scene must not quote
api_token: abc123-not-a-real-token
password: hunter2
